/* SPDX-License-Identifier: MIT */
#pragma once
// The tie rule every ray backend applies where surfaces meet (docs/ARCHITECTURE.md,
// "When surfaces meet"): levels stand walls on floors face on face, stack boxes and
// duplicate faces, so a ray that leaves one object exactly where it enters the next is
// common, and its class must not depend on which backend breaks the tie.
//
// The rule: when the first hit within tfar is a front face at distance t and some back
// face is hit at a distance in [t - kSurfaceTieEpsilon, min(t + kSurfaceTieEpsilon,
// tfar)], the ray is Collided (it starts inside the object it leaves there). Coplanar
// faces of the same facing are one face and keep that facing's class. A ray starts
// kSurfaceTieEpsilon past its origin, so a camera point that close to a surface is on
// it: its class follows the direction the ray leaves in, whichever side of the surface
// float rounding put the point.

namespace cinetrack {

// Metres along the ray. Far above float error in t at level scale (a few ulps at 100 m
// is about 1e-5 m), far below the thinnest closed mesh a level holds. The Vulkan shaders
// use the same value (CT_SURFACE_TIE_EPSILON, shaders/ShaderBindings.h).
constexpr float kSurfaceTieEpsilon = 1e-4f;

}  // namespace cinetrack
