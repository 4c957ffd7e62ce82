// SPDX-License-Identifier: MIT
// Converting between Unity's frame and cinetrack's. The math is plain C# and compiles under
// plain Mono/.NET; the overloads for UnityEngine types (Vector3, Quaternion, Matrix4x4, Mesh)
// are compiled only inside Unity (UNITY_5_3_OR_NEWER is defined by every Unity since 5.3).
//
// The two frames
//   Unity      left-handed, +Y up, +Z forward, +X right, metres. A Camera looks along +Z.
//   cinetrack  right-handed, +Y up, metres. A camera looks along its local -Z (OpenGL).
//
// The mapping is the mirror S = diag(1, 1, -1): (x, y, z)_Unity <-> (x, y, -z)_cinetrack,
// the same formula both ways (S is its own inverse). What each quantity does under it:
//   points, velocities, directions   negate z.
//   4x4 matrices                     M' = S4 M S4 with S4 = diag(1, 1, -1, 1): negate the
//                                    elements (r, c) where exactly one of r, c is 2 (the z
//                                    row or the z column, not both), i.e. m02, m12, m32, m20,
//                                    m21, m23. Column-major in and out (Unity's Matrix4x4
//                                    indexer [i] is column-major too).
//   quaternions (x, y, z, w)         S R S is the rotation about the mirrored *axial* vector
//                                    det(S) S a = (-ax, -ay, az) by the same angle, so
//                                    q' = (-x, -y, z, w), which is the same rotation as
//                                    (x, y, -z, -w) (q and -q are one rotation).
//   camera orientation               cinetrack's camera looks along local -Z; S maps -Z to
//                                    +Z, Unity's camera forward, and keeps +Y up: so a
//                                    cinetrack camera orientation converted as above is
//                                    exactly the Unity Camera's rotation, no extra turn.
//   yaw rates                        Unity's positive yaw (about +Y) turns right (Z toward
//                                    X); cinetrack's positive yaw_rate turns left. ct = -unity.
//   triangles                        a mirror flips winding: reverse each triangle's index
//                                    order (swap 2nd and 3rd). Unity's front faces are
//                                    clockwise seen from outside in its left-handed frame,
//                                    which after the mirror is cinetrack's counter-clockwise
//                                    only once reversed; without it every outside hit would
//                                    read as a back face (a collision).
using System;

namespace Cinetrack
{
    public static class UnityConversion
    {
        // ---- Points, vectors ----------------------------------------------------------

        /// <summary>A Unity position (or velocity, or direction) to cinetrack's frame.</summary>
        public static Double3 PositionToCinetrack(double x, double y, double z) { return new Double3(x, y, -z); }

        public static Double3 PositionToCinetrack(Double3 unity) { return new Double3(unity.X, unity.Y, -unity.Z); }

        /// <summary>A cinetrack position (or velocity, or direction) to Unity's frame.</summary>
        public static Double3 PositionToUnity(Double3 cinetrack) { return new Double3(cinetrack.X, cinetrack.Y, -cinetrack.Z); }

        /// <summary>Velocities and directions convert exactly as positions (no unit change).</summary>
        public static Double3 VectorToCinetrack(Double3 unity) { return PositionToCinetrack(unity); }

        public static Double3 VectorToUnity(Double3 cinetrack) { return PositionToUnity(cinetrack); }

        // ---- Rotations ----------------------------------------------------------------

        /// <summary>A Unity quaternion (x, y, z, w) to cinetrack's: (-x, -y, z, w).</summary>
        public static Double4 RotationToCinetrack(Double4 unity) { return new Double4(-unity.X, -unity.Y, unity.Z, unity.W); }

        /// <summary>A cinetrack quaternion (x, y, z, w) to Unity's: (-x, -y, z, w).</summary>
        public static Double4 RotationToUnity(Double4 cinetrack) { return new Double4(-cinetrack.X, -cinetrack.Y, cinetrack.Z, cinetrack.W); }

        /// <summary>The rotation for a Unity Camera (looking along its +Z) that looks where the
        /// cinetrack pose looks (along its -Z): the plain rotation conversion, see the top.</summary>
        public static Double4 CameraRotationToUnity(Double4 cinetrackOrientation) { return RotationToUnity(cinetrackOrientation); }

        /// <summary>A Unity yaw rate (rad/s about +Y, positive turns right) to
        /// ct_target_state.yaw_rate (rad/s, positive turns left).</summary>
        public static double YawRateToCinetrack(double unityRadiansPerSecond) { return -unityRadiansPerSecond; }

        /// <summary>As YawRateToCinetrack, from degrees per second (Transform.eulerAngles.y deltas).</summary>
        public static double YawRateDegreesToCinetrack(double unityDegreesPerSecond)
        {
            return -unityDegreesPerSecond * (Math.PI / 180.0);
        }

        // ---- Matrices -----------------------------------------------------------------

        /// <summary>S4 M S4 of a column-major 4x4 into output (which may be the input).</summary>
        public static void MirrorMatrix(double[] columnMajor16, double[] output)
        {
            if (columnMajor16 == null) throw new ArgumentNullException("columnMajor16");
            if (output == null) throw new ArgumentNullException("output");
            if (columnMajor16.Length != 16 || output.Length != 16) throw new ArgumentException("expected 16 doubles");
            for (int column = 0; column < 4; ++column)
                for (int row = 0; row < 4; ++row)
                {
                    int i = column * 4 + row;
                    bool flip = (row == 2) != (column == 2);
                    output[i] = flip ? -columnMajor16[i] : columnMajor16[i];
                }
        }

        /// <summary>A Unity local-to-world matrix (column-major) to a cinetrack transform16,
        /// for meshes whose vertices went through VerticesToCinetrack, into output16 (which
        /// may be the input). No allocation: keep one output array per moving object.</summary>
        public static void MatrixToCinetrack(double[] unityColumnMajor16, double[] output16)
        {
            MirrorMatrix(unityColumnMajor16, output16);
        }

        /// <summary>A cinetrack transform16 to a Unity column-major matrix, into output16.</summary>
        public static void MatrixToUnity(double[] cinetrackColumnMajor16, double[] output16)
        {
            MirrorMatrix(cinetrackColumnMajor16, output16);
        }

        // ---- Meshes -------------------------------------------------------------------

        /// <summary>Unity xyz vertex floats to cinetrack's (negated z), into output (may be the input).</summary>
        public static void VerticesToCinetrack(float[] unityXyz, float[] output)
        {
            if (unityXyz == null) throw new ArgumentNullException("unityXyz");
            if (output == null || output.Length < unityXyz.Length) throw new ArgumentException("output too short");
            for (int i = 0; i + 2 < unityXyz.Length; i += 3)
            {
                output[i] = unityXyz[i];
                output[i + 1] = unityXyz[i + 1];
                output[i + 2] = -unityXyz[i + 2];
            }
        }

        public static float[] VerticesToCinetrack(float[] unityXyz)
        {
            var output = new float[unityXyz.Length];
            VerticesToCinetrack(unityXyz, output);
            return output;
        }

        /// <summary>Unity's triangle list (Mesh.triangles) to cinetrack's: each triangle's
        /// index order reversed, because the conversion is a mirror.</summary>
        public static uint[] TrianglesToCinetrack(int[] unityTriangles)
        {
            if (unityTriangles == null) throw new ArgumentNullException("unityTriangles");
            if (unityTriangles.Length % 3 != 0) throw new ArgumentException("a triangle list's length is a multiple of 3");
            var output = new uint[unityTriangles.Length];
            for (int i = 0; i < unityTriangles.Length; i += 3)
            {
                output[i] = checked((uint)unityTriangles[i]);
                output[i + 1] = checked((uint)unityTriangles[i + 2]);
                output[i + 2] = checked((uint)unityTriangles[i + 1]);
            }
            return output;
        }

        /// <summary>cinetrack triangles back to a Unity triangle list (reversed again).</summary>
        public static int[] TrianglesToUnity(uint[] cinetrackTriangles)
        {
            if (cinetrackTriangles == null) throw new ArgumentNullException("cinetrackTriangles");
            if (cinetrackTriangles.Length % 3 != 0) throw new ArgumentException("a triangle list's length is a multiple of 3");
            var output = new int[cinetrackTriangles.Length];
            for (int i = 0; i < cinetrackTriangles.Length; i += 3)
            {
                output[i] = checked((int)cinetrackTriangles[i]);
                output[i + 1] = checked((int)cinetrackTriangles[i + 2]);
                output[i + 2] = checked((int)cinetrackTriangles[i + 1]);
            }
            return output;
        }

        // ---- Whole structs ------------------------------------------------------------

        /// <summary>A ct_target_state from Unity values (metres, m/s, rad/s; positive yaw right).</summary>
        public static TargetState TargetToCinetrack(Double3 position, Double3 velocity, Double3 desiredVelocity,
                                                    double yawRateRadiansPerSecond, int behavior = 0)
        {
            var target = TargetState.Create();
            target.Behavior = behavior;
            target.Position = PositionToCinetrack(position);
            target.Velocity = VectorToCinetrack(velocity);
            target.DesiredVelocity = VectorToCinetrack(desiredVelocity);
            target.YawRate = YawRateToCinetrack(yawRateRadiansPerSecond);
            return target;
        }

        /// <summary>A camera pose as a Unity Camera's position, rotation and look-at point.</summary>
        public static void PoseToUnity(CameraPose pose, out Double3 position, out Double4 rotation, out Double3 lookAt)
        {
            position = PositionToUnity(pose.Position);
            rotation = CameraRotationToUnity(pose.Orientation);
            lookAt = PositionToUnity(pose.LookAt);
        }

        // ---- Colliders ----------------------------------------------------------------

        /// <summary>The unit cube ([-0.5, 0.5] on every axis) in cinetrack's frame, its
        /// triangles counter-clockwise seen from outside: the mesh every box-shaped collider
        /// is an instance of (the cube is its own mirror, so the instance's transform is
        /// the collider's Unity matrix through MatrixToCinetrack). New arrays: call it once.</summary>
        public static void UnitCube(out float[] xyz, out uint[] indices)
        {
            xyz = new float[] {
                -0.5f, -0.5f, -0.5f, 0.5f, -0.5f, -0.5f, 0.5f, 0.5f, -0.5f, -0.5f, 0.5f, -0.5f,
                -0.5f, -0.5f, 0.5f,  0.5f, -0.5f, 0.5f,  0.5f, 0.5f, 0.5f,  -0.5f, 0.5f, 0.5f };
            indices = new uint[] {
                0, 3, 2, 0, 2, 1, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5 };
        }

#if UNITY_5_3_OR_NEWER
        // ---- UnityEngine types (compiled inside Unity only) ---------------------------

        public static Double3 ToCinetrack(UnityEngine.Vector3 v) { return new Double3(v.x, v.y, -v.z); }

        public static UnityEngine.Vector3 ToUnityVector(Double3 v) { return new UnityEngine.Vector3((float)v.X, (float)v.Y, (float)-v.Z); }

        public static Double4 ToCinetrack(UnityEngine.Quaternion q) { return new Double4(-q.x, -q.y, q.z, q.w); }

        public static UnityEngine.Quaternion ToUnityQuaternion(Double4 q)
        {
            return new UnityEngine.Quaternion((float)-q.X, (float)-q.Y, (float)q.Z, (float)q.W);
        }

        /// <summary>A Unity Matrix4x4 (e.g. Transform.localToWorldMatrix) to a cinetrack
        /// transform16, into output16 (16 doubles). No allocation.</summary>
        public static void ToCinetrack(UnityEngine.Matrix4x4 m, double[] output16)
        {
            if (output16 == null || output16.Length != 16) throw new ArgumentException("expected 16 doubles", "output16");
            for (int i = 0; i < 16; ++i) output16[i] = m[i]; // Matrix4x4[i] is column-major
            MirrorMatrix(output16, output16);
        }

        /// <summary>A Unity mesh (every submesh's triangles) as cinetrack vertices and indices.</summary>
        public static void MeshToCinetrack(UnityEngine.Mesh mesh, out float[] xyz, out uint[] indices)
        {
            UnityEngine.Vector3[] vertices = mesh.vertices;
            xyz = new float[vertices.Length * 3];
            for (int i = 0; i < vertices.Length; ++i)
            {
                xyz[3 * i] = vertices[i].x;
                xyz[3 * i + 1] = vertices[i].y;
                xyz[3 * i + 2] = -vertices[i].z;
            }
            indices = TrianglesToCinetrack(mesh.triangles);
        }

        public static TargetState TargetToCinetrack(UnityEngine.Vector3 position, UnityEngine.Vector3 velocity,
                                                    UnityEngine.Vector3 desiredVelocity, float yawRateRadiansPerSecond,
                                                    int behavior = 0)
        {
            return TargetToCinetrack(new Double3(position.x, position.y, position.z),
                                     new Double3(velocity.x, velocity.y, velocity.z),
                                     new Double3(desiredVelocity.x, desiredVelocity.y, desiredVelocity.z),
                                     yawRateRadiansPerSecond, behavior);
        }

        /// <summary>Whether a collider can be fed as an obstacle, and how: a BoxCollider is
        /// the unit cube under its exact oriented box; a MeshCollider is its sharedMesh (which
        /// must be readable: Read/Write enabled in its import settings, or a player build has
        /// only the cooked physics copy and no vertices to read); a SphereCollider,
        /// CapsuleCollider or any other is the unit cube under its world bounds, a
        /// conservative box. Writes the instance transform (cinetrack frame) into output16
        /// and returns the mesh to use, or null for "the unit cube". No allocation.</summary>
        public static UnityEngine.Mesh ColliderToCinetrack(UnityEngine.Collider collider, double[] output16)
        {
            var box = collider as UnityEngine.BoxCollider;
            if (box != null)
            {
                ToCinetrack(box.transform.localToWorldMatrix *
                                UnityEngine.Matrix4x4.TRS(box.center, UnityEngine.Quaternion.identity, box.size),
                            output16);
                return null;
            }
            var meshCollider = collider as UnityEngine.MeshCollider;
            if (meshCollider != null && meshCollider.sharedMesh != null)
            {
                ToCinetrack(meshCollider.transform.localToWorldMatrix, output16);
                return meshCollider.sharedMesh;
            }
            UnityEngine.Bounds bounds = collider.bounds;
            ToCinetrack(UnityEngine.Matrix4x4.TRS(bounds.center, UnityEngine.Quaternion.identity, bounds.size), output16);
            return null;
        }

        /// <summary>Applies a pose to a Unity camera's transform.</summary>
        public static void ApplyPose(CameraPose pose, UnityEngine.Transform camera)
        {
            camera.position = ToUnityVector(pose.Position);
            camera.rotation = ToUnityQuaternion(pose.Orientation);
        }
#endif
    }
}
