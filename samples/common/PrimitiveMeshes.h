/* SPDX-License-Identifier: MIT */
#pragma once
// The primitives of the scene files as unit meshes centred on the origin, inside
// [-0.5, 0.5]^3; an instance's transform scales them to size. Every mesh is closed and
// wound counter-clockwise seen from outside.

#include "samples/common/MeshData.h"

namespace ctsamples {

MeshData makeUnitBox();
// A UV sphere of diameter 1: segments around the Y axis (>= 3), rings from pole to pole
// (>= 2). Its vertices lie on the sphere, so the faces are slightly inside it.
MeshData makeUnitSphere(int segments, int rings);
// A cylinder along Y, diameter 1 and height 1, its round side cut into segments (>= 3).
MeshData makeUnitCylinder(int segments);
// A wedge: full-width bottom, vertical back face at z = +0.5, and the slope rising from the
// bottom edge at z = -0.5 to the top edge at z = +0.5 (so one walks up it along +Z).
MeshData makeUnitRamp();

}  // namespace ctsamples
