// SPDX-License-Identifier: MIT
// Checks CinetrackUnity.cs (compiled without UnityEngine): the mirror round-trips, matrices,
// quaternions and points agree with each other, a converted cinetrack camera rotation makes
// a Unity camera (looking along +Z) look at the pose's look-at point, and a closed Unity
// mesh converted with reversed triangles reads as outside from outside in the real library.
//
//   mono UnityConversionTest.exe        (exit status 0 only when every check passed)
using System;
using System.Linq;

namespace Cinetrack.Tests
{
    static class UnityConversionTest
    {
        static int Main()
        {
            var run = new TestRun();
            run.Add("round_trips", () => RoundTrips(run));
            run.Add("quaternions_agree_with_matrices", () => QuaternionsAgree(run));
            run.Add("transforms_agree_with_points", () => TransformsAgree(run));
            run.Add("yaw", () => Yaw(run));
            run.Add("camera_looks_at_the_look_at_point", () => CameraLooksAt(run));
            run.Add("camera_from_a_real_tracker", () => CameraFromTracker(run));
            run.Add("mesh_stays_outside_in", () => MeshThroughLibrary(run));
            run.Add("unit_cube_of_box_colliders", () => UnitCube(run));
            return run.Run();
        }

        // The collider cube is the box every C# and C host test builds its scene from (whose
        // outward winding they check), and a ray into it from outside is occluded, not a
        // collision, under a mirrored rotated Unity matrix.
        static void UnitCube(TestRun run)
        {
            float[] xyz;
            uint[] indices;
            UnityConversion.UnitCube(out xyz, out indices);
            run.Check(xyz.SequenceEqual(Scenario.BoxVertices), "unit cube vertices");
            run.Check(indices.SequenceEqual(Scenario.BoxTriangles), "unit cube triangles");
            using (var context = new Context(BackendKind.Embree, 1))
            using (var scene = context.CreateScene())
            {
                uint cube = scene.AddMesh(xyz, indices);
                var transform = new double[16];
                UnityConversion.MatrixToCinetrack(Trs(AxisAngle(0, 1, 0, 0.4), new Double3(2, 1, 3), new Double3(0, 0, 5)), transform);
                scene.AddInstance(cube, transform);
                scene.Commit();
                // Unity (0, 0, 5) is cinetrack (0, 0, -5).
                var origins = new float[] { 0, 0, 0, 0, 0, -5 };
                var targets = new float[] { 0, 0, -5, 0, 0, 0 };
                var classes = new byte[2];
                scene.ClassifyRays(origins, targets, classes);
                run.Check(classes[0] == (byte)RayClass.Occluded, "ray from outside: class " + classes[0]);
                run.Check(classes[1] == (byte)RayClass.Collided, "ray from inside: class " + classes[1]);
            }
        }

        // ---- small math of the test's own (Unity's, on plain doubles) ---------------------

        static Double4 AxisAngle(double x, double y, double z, double angle)
        {
            double n = Math.Sqrt(x * x + y * y + z * z), s = Math.Sin(angle / 2);
            return new Double4(x / n * s, y / n * s, z / n * s, Math.Cos(angle / 2));
        }

        static Double4 Mul(Double4 a, Double4 b)
        {
            return new Double4(a.W * b.X + a.X * b.W + a.Y * b.Z - a.Z * b.Y,
                               a.W * b.Y - a.X * b.Z + a.Y * b.W + a.Z * b.X,
                               a.W * b.Z + a.X * b.Y - a.Y * b.X + a.Z * b.W,
                               a.W * b.W - a.X * b.X - a.Y * b.Y - a.Z * b.Z);
        }

        /// <summary>Column-major 3x3 of a unit quaternion (the usual algebra, which is also what
        /// Unity's Quaternion * Vector3 computes).</summary>
        static double[] Matrix3(Double4 q)
        {
            double x = q.X, y = q.Y, z = q.Z, w = q.W;
            return new[] {
                1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w),
                2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y) };
        }

        static Double3 Rotate(Double4 q, Double3 v)
        {
            double[] r = Matrix3(q);
            return new Double3(r[0] * v.X + r[3] * v.Y + r[6] * v.Z,
                               r[1] * v.X + r[4] * v.Y + r[7] * v.Z,
                               r[2] * v.X + r[5] * v.Y + r[8] * v.Z);
        }

        // The conversions write into caller-owned arrays; these wrap them for the checks.
        static double[] MatrixToCinetrack(double[] unity16)
        {
            var output = new double[16];
            UnityConversion.MatrixToCinetrack(unity16, output);
            return output;
        }

        static double[] MatrixToUnity(double[] cinetrack16)
        {
            var output = new double[16];
            UnityConversion.MatrixToUnity(cinetrack16, output);
            return output;
        }

        static double[] Trs(Double4 q, Double3 scale, Double3 t)
        {
            double[] r = Matrix3(q);
            var m = new double[16];
            for (int c = 0; c < 3; ++c)
                for (int k = 0; k < 3; ++k) m[c * 4 + k] = r[c * 3 + k] * scale[c];
            m[12] = t.X; m[13] = t.Y; m[14] = t.Z; m[15] = 1;
            return m;
        }

        static Double3 Apply(double[] m, Double3 p)
        {
            return new Double3(m[0] * p.X + m[4] * p.Y + m[8] * p.Z + m[12],
                               m[1] * p.X + m[5] * p.Y + m[9] * p.Z + m[13],
                               m[2] * p.X + m[6] * p.Y + m[10] * p.Z + m[14]);
        }

        static Double3 Sub(Double3 a, Double3 b) { return new Double3(a.X - b.X, a.Y - b.Y, a.Z - b.Z); }

        static Double3 Normalized(Double3 v)
        {
            double n = Math.Sqrt(v.X * v.X + v.Y * v.Y + v.Z * v.Z);
            return new Double3(v.X / n, v.Y / n, v.Z / n);
        }

        static double Dot(Double3 a, Double3 b) { return a.X * b.X + a.Y * b.Y + a.Z * b.Z; }

        static void Near3(TestRun run, Double3 a, Double3 b, double tol, string what)
        {
            run.Check(Math.Abs(a.X - b.X) <= tol && Math.Abs(a.Y - b.Y) <= tol && Math.Abs(a.Z - b.Z) <= tol,
                      what + ": " + a + " vs " + b);
        }

        static void NearN(TestRun run, double[] a, double[] b, double tol, string what)
        {
            bool ok = a.Length == b.Length;
            for (int i = 0; ok && i < a.Length; ++i) ok = Math.Abs(a[i] - b[i]) <= tol;
            run.Check(ok, what + ": [" + string.Join(", ", a) + "] vs [" + string.Join(", ", b) + "]");
        }

        // ---- cases --------------------------------------------------------------------------

        static void RoundTrips(TestRun run)
        {
            var p = new Double3(1.25, -2.5, 3.75);
            Near3(run, UnityConversion.PositionToCinetrack(p), new Double3(1.25, -2.5, -3.75), 0, "z negated");
            Near3(run, UnityConversion.PositionToUnity(UnityConversion.PositionToCinetrack(p)), p, 0, "position");
            Near3(run, UnityConversion.VectorToUnity(UnityConversion.VectorToCinetrack(p)), p, 0, "vector");
            Near3(run, UnityConversion.PositionToCinetrack(1.25, -2.5, 3.75), UnityConversion.PositionToCinetrack(p), 0, "xyz overload");

            Double4 q = AxisAngle(0.3, -0.5, 0.8, 1.1);
            Double4 back = UnityConversion.RotationToUnity(UnityConversion.RotationToCinetrack(q));
            run.Check(back.X == q.X && back.Y == q.Y && back.Z == q.Z && back.W == q.W, "quaternion round trip");

            double[] m = Trs(q, new Double3(2, 0.5, 3), new Double3(10, -2, 7));
            NearN(run, MatrixToUnity(MatrixToCinetrack(m)), m, 0, "matrix round trip");
            var inPlace = (double[])m.Clone();
            UnityConversion.MirrorMatrix(inPlace, inPlace);
            NearN(run, inPlace, MatrixToCinetrack(m), 0, "matrix in place");

            float[] xyz = { 1, 2, 3, -4, 5, -6 };
            float[] converted = UnityConversion.VerticesToCinetrack(xyz);
            run.Check(converted.SequenceEqual(new float[] { 1, 2, -3, -4, 5, 6 }), "vertices");
            run.Check(UnityConversion.VerticesToCinetrack(converted).SequenceEqual(xyz), "vertices round trip");

            int[] triangles = { 0, 1, 2, 3, 4, 5 };
            uint[] reversed = UnityConversion.TrianglesToCinetrack(triangles);
            run.Check(reversed.SequenceEqual(new uint[] { 0, 2, 1, 3, 5, 4 }), "triangles reversed");
            run.Check(UnityConversion.TrianglesToUnity(reversed).SequenceEqual(triangles), "triangles round trip");
            run.ThrowsManaged<ArgumentException>(() => UnityConversion.TrianglesToCinetrack(new[] { 0, 1 }), "2 indices");
            run.ThrowsManaged<OverflowException>(() => UnityConversion.TrianglesToCinetrack(new[] { 0, 1, -1 }), "negative index");
        }

        /// <summary>R(q') = S R(q) S for the quaternion conversion, and (x, y, -z, -w) is the
        /// same rotation as (-x, -y, z, w).</summary>
        static void QuaternionsAgree(TestRun run)
        {
            var rng = new Random(7);
            for (int n = 0; n < 50; ++n)
            {
                Double4 q = AxisAngle(rng.NextDouble() - 0.5, rng.NextDouble() - 0.5, rng.NextDouble() - 0.5, 6 * rng.NextDouble() - 3);
                double[] r = Matrix3(q);
                double[] mirrored = new double[9];
                for (int c = 0; c < 3; ++c)
                    for (int k = 0; k < 3; ++k) mirrored[c * 3 + k] = ((c == 2) != (k == 2) ? -1 : 1) * r[c * 3 + k];
                NearN(run, Matrix3(UnityConversion.RotationToCinetrack(q)), mirrored, 1e-12, "S R S");
                NearN(run, Matrix3(new Double4(q.X, q.Y, -q.Z, -q.W)), mirrored, 1e-12, "(x, y, -z, -w)");
                // The 4x4 conversion of the rotation's matrix agrees with the quaternion's.
                double[] m4 = MatrixToCinetrack(Trs(q, new Double3(1, 1, 1), new Double3(0, 0, 0)));
                double[] r4 = Matrix3(UnityConversion.RotationToCinetrack(q));
                for (int c = 0; c < 3; ++c)
                    NearN(run, new[] { m4[c * 4], m4[c * 4 + 1], m4[c * 4 + 2] }, new[] { r4[c * 3], r4[c * 3 + 1], r4[c * 3 + 2] },
                          1e-12, "matrix vs quaternion column " + c);
            }
        }

        /// <summary>A point moved in Unity then converted lands where the converted matrix moves
        /// the converted point.</summary>
        static void TransformsAgree(TestRun run)
        {
            double[] m = Trs(AxisAngle(-0.2, 0.9, 0.4, 2.3), new Double3(1.5, -2, 0.7), new Double3(-3, 8.2, 0.15));
            double[] mc = MatrixToCinetrack(m);
            var p = new Double3(0.4, -0.75, 2.1);
            Near3(run, UnityConversion.PositionToCinetrack(Apply(m, p)), Apply(mc, UnityConversion.PositionToCinetrack(p)), 1e-12,
                  "S M p == M' S p");
            run.Check(mc[3] == 0 && mc[7] == 0 && mc[11] == 0 && mc[15] == 1, "still affine");
        }

        static void Yaw(TestRun run)
        {
            // Unity: positive yaw about +Y turns forward (+Z) toward right (+X).
            Double4 yaw = AxisAngle(0, 1, 0, 0.4);
            Near3(run, Rotate(yaw, new Double3(0, 0, 1)), new Double3(Math.Sin(0.4), 0, Math.Cos(0.4)), 1e-12, "Unity yaw turns right");
            // Converted, that is a rotation about +Y by -0.4: what YawRateToCinetrack says.
            Double4 converted = UnityConversion.RotationToCinetrack(yaw);
            Double4 expected = AxisAngle(0, 1, 0, UnityConversion.YawRateToCinetrack(0.4));
            run.Check(Math.Abs(converted.X - expected.X) < 1e-12 && Math.Abs(converted.Y - expected.Y) < 1e-12 &&
                      Math.Abs(converted.Z - expected.Z) < 1e-12 && Math.Abs(converted.W - expected.W) < 1e-12,
                      "yaw quaternion vs yaw rate: " + converted + " vs " + expected);
            run.Near(UnityConversion.YawRateDegreesToCinetrack(90), -Math.PI / 2, 1e-12, "degrees");
            TargetState t = UnityConversion.TargetToCinetrack(new Double3(1, 0, 2), new Double3(0, 0, 1.5), new Double3(0, 0, 1.5), 0.5, 2);
            run.Check(t.StructSize == TargetState.Size && t.Behavior == 2, "struct size and behaviour");
            Near3(run, t.Position, new Double3(1, 0, -2), 0, "target position");
            Near3(run, t.Velocity, new Double3(0, 0, -1.5), 0, "target velocity");
            run.Near(t.YawRate, -0.5, 0, "target yaw rate");
        }

        /// <summary>A cinetrack camera (looking along its -Z) at position, looking at lookAt.</summary>
        static Double4 CinetrackLookAt(Double3 position, Double3 lookAt)
        {
            Double3 d = Normalized(Sub(lookAt, position));
            double yaw = Math.Atan2(-d.X, -d.Z), pitch = Math.Asin(d.Y);
            return Mul(AxisAngle(0, 1, 0, yaw), AxisAngle(1, 0, 0, pitch));
        }

        static void CheckUnityCamera(TestRun run, Double3 ctPosition, Double4 ctOrientation, Double3 ctLookAt, double tol, string what)
        {
            var pose = CameraPose.Create();
            pose.Position = ctPosition;
            pose.Orientation = ctOrientation;
            pose.LookAt = ctLookAt;
            Double3 position, lookAt;
            Double4 rotation;
            UnityConversion.PoseToUnity(pose, out position, out rotation, out lookAt);
            // Unity's camera looks along its +Z: that must be the way to the look-at point.
            Double3 forward = Rotate(rotation, new Double3(0, 0, 1));
            Near3(run, forward, Normalized(Sub(lookAt, position)), tol, what + ": Unity forward");
            // No roll: the camera's right stays horizontal and its up points up.
            Double3 right = Rotate(rotation, new Double3(1, 0, 0)), up = Rotate(rotation, new Double3(0, 1, 0));
            run.Check(Math.Abs(right.Y) < 1e-6 && up.Y > 0, what + ": no roll (right " + right + ", up " + up + ")");
            // A proper rotation, no mirror hidden in it: right x up = forward.
            var cross = new Double3(right.Y * up.Z - right.Z * up.Y, right.Z * up.X - right.X * up.Z, right.X * up.Y - right.Y * up.X);
            Near3(run, cross, forward, 1e-9, what + ": right x up == forward");
            Near3(run, UnityConversion.VectorToUnity(Rotate(ctOrientation, new Double3(0, 1, 0))), up, 1e-12, what + ": up");
        }

        static void CameraLooksAt(TestRun run)
        {
            var cases = new[] {
                new[] { new Double3(1, 1.6, 4), new Double3(-2, 1, -3) },
                new[] { new Double3(0, 2, 0), new Double3(0, 1, -5) },
                new[] { new Double3(-3, 0.5, 2), new Double3(4, 2.5, 3) },
                new[] { new Double3(5, 3, -5), new Double3(0, 0, 0) } };
            foreach (var c in cases)
            {
                Double4 q = CinetrackLookAt(c[0], c[1]);
                Near3(run, Rotate(q, new Double3(0, 0, -1)), Normalized(Sub(c[1], c[0])), 1e-12, "the test's own cinetrack camera");
                CheckUnityCamera(run, c[0], q, c[1], 1e-12, "camera at " + c[0]);
            }
        }

        static void CameraFromTracker(TestRun run)
        {
            using (var context = new Context(BackendKind.Embree))
            using (var scene = context.CreateScene())
            {
                Scenario.Build(scene);
                using (var tracker = scene.CreateTracker(Scenario.Config))
                {
                    for (int frame = 1; frame <= 90; ++frame)
                    {
                        CameraPose pose = tracker.Update(Scenario.Dt, Scenario.Walking(frame * Scenario.Dt));
                        // The library's own pose looks at its look_at point along -Z...
                        Double3 dir = Normalized(Sub(pose.LookAt, pose.Position));
                        if (frame % 30 != 0) continue;
                        Near3(run, Rotate(pose.Orientation, new Double3(0, 0, -1)), dir, 1e-6, "library pose frame " + frame);
                        // ...and so does the converted one in Unity along +Z.
                        CheckUnityCamera(run, pose.Position, pose.Orientation, pose.LookAt, 1e-6, "tracker frame " + frame);
                    }
                }
            }
        }

        /// <summary>Six times the signed volume: &gt; 0 when the usual cross product of every
        /// triangle points outward.</summary>
        static double SignedVolume(float[] v, uint[] t)
        {
            double s = 0;
            for (int i = 0; i < t.Length; i += 3)
            {
                uint a = 3 * t[i], b = 3 * t[i + 1], c = 3 * t[i + 2];
                s += v[a] * ((double)v[b + 1] * v[c + 2] - (double)v[b + 2] * v[c + 1]) -
                     v[a + 1] * ((double)v[b] * v[c + 2] - (double)v[b + 2] * v[c]) +
                     v[a + 2] * ((double)v[b] * v[c + 1] - (double)v[b + 1] * v[c]);
            }
            return s;
        }

        static byte Classify(Scene scene, Double3 unityFrom, Double3 unityTo)
        {
            Double3 a = UnityConversion.PositionToCinetrack(unityFrom), b = UnityConversion.PositionToCinetrack(unityTo);
            return scene.ClassifyRays(new[] { (float)a.X, (float)a.Y, (float)a.Z }, new[] { (float)b.X, (float)b.Y, (float)b.Z })[0];
        }

        static void MeshThroughLibrary(TestRun run)
        {
            // A Unity cube: front faces clockwise seen from outside in Unity's left-handed frame,
            // which as coordinates is the usual cross product pointing outward: the same index
            // list as cinetrack's box, read in Unity coordinates.
            int[] unityTriangles = Scenario.BoxTriangles.Select(i => (int)i).ToArray();
            float[] unityVertices = Scenario.BoxVertices;
            run.Check(SignedVolume(unityVertices, Scenario.BoxTriangles) > 0, "the Unity cube faces outward in Unity coordinates");
            float[] xyz = UnityConversion.VerticesToCinetrack(unityVertices);
            uint[] indices = UnityConversion.TrianglesToCinetrack(unityTriangles);
            run.Check(SignedVolume(xyz, Scenario.BoxTriangles) < 0, "mirrored but not reversed: inside out");
            run.Check(SignedVolume(xyz, indices) > 0, "mirrored and reversed: outward");

            using (var context = new Context(BackendKind.Embree))
            using (var scene = context.CreateScene())
            {
                uint mesh = scene.AddMesh(xyz, indices);
                // Placed by a Unity transform: 2 m cube, yawed 30 degrees, 5 m ahead (+Z), 1 m up.
                double[] unityMatrix = Trs(AxisAngle(0, 1, 0, 30 * Math.PI / 180), new Double3(2, 2, 2), new Double3(0, 1, 5));
                uint instance = scene.AddInstance(mesh, MatrixToCinetrack(unityMatrix));
                scene.Commit();
                run.Check(Classify(scene, new Double3(0, 1, 0), new Double3(0, 1, 10)) == (byte)RayClass.Occluded, "outside -> occluded");
                run.Check(Classify(scene, new Double3(0.1, 1.2, 5.1), new Double3(0, 1, 10)) == (byte)RayClass.Collided, "inside -> collided");
                run.Check(Classify(scene, new Double3(-4, 1, 0), new Double3(-4, 1, 10)) == (byte)RayClass.Visible, "beside -> visible");
                scene.RemoveInstance(instance);

                // Negative control: the mirrored mesh without the reversal reads inside out.
                uint wrong = scene.AddMesh(xyz, Scenario.BoxTriangles);
                scene.AddInstance(wrong, MatrixToCinetrack(unityMatrix));
                scene.Commit();
                run.Check(Classify(scene, new Double3(0, 1, 0), new Double3(0, 1, 10)) == (byte)RayClass.Collided,
                          "without the reversal, outside reads as a collision");
            }
        }
    }
}
