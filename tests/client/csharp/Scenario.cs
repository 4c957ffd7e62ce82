// SPDX-License-Identifier: MIT
// The scene, target and probe of tests/client/c_tracker_host.c, shared by the C# tests.
using System;

namespace Cinetrack.Tests
{
    static class Scenario
    {
        public static readonly float[] BoxVertices = {
            -0.5f, -0.5f, -0.5f, 0.5f, -0.5f, -0.5f, 0.5f, 0.5f, -0.5f, -0.5f, 0.5f, -0.5f,
            -0.5f, -0.5f, 0.5f,  0.5f, -0.5f, 0.5f,  0.5f, 0.5f, 0.5f,  -0.5f, 0.5f, 0.5f };
        public static readonly uint[] BoxTriangles = {
            0, 3, 2, 0, 2, 1, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
            3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5 };
        public const string Config = "{\"threads\": {\"async\": false}, \"tracks\": {\"count\": 800}, \"prediction\": {\"predictor\": \"constant_velocity\"}}";
        public const double Dt = 1.0 / 60.0, Speed = 1.5;

        public static double[] Box(double x0, double y0, double z0, double x1, double y1, double z1)
        {
            return new[] { x1 - x0, 0, 0, 0, 0, y1 - y0, 0, 0, 0, 0, z1 - z0, 0,
                           0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1), 1 };
        }

        public static uint Build(Scene scene)
        {
            uint box = scene.AddMesh(BoxVertices, BoxTriangles);
            scene.AddInstance(box, Box(-40, -1, -40, 40, 0, 40));  // floor
            scene.AddInstance(box, Box(1.5, 0, -30, 1.7, 3, 6));   // a wall on the right
            scene.AddInstance(box, Box(-3.5, 0, -9, -2.5, 3, -8)); // a pillar on the left
            scene.Commit();
            return box;
        }

        public static TargetState Walking(double t)
        {
            var target = new TargetState();  // StructSize is set by Tracker.Update
            target.Position = new Double3(0, 0, -Speed * t);
            target.Velocity = new Double3(0, 0, -Speed);
            target.DesiredVelocity = new Double3(0, 0, -Speed);
            return target;
        }

        /// <summary>Fraction of 64 rays from the camera that reach the target sphere (0.4 m).</summary>
        public static double Probe(Scene scene, Double3 camera, Double3 centre, float[] origins, float[] targets, byte[] classes)
        {
            double dx = camera.X - centre.X, dy = camera.Y - centre.Y, dz = camera.Z - centre.Z;
            if (Math.Sqrt(dx * dx + dy * dy + dz * dz) < 0.7) return 0.0;
            for (int i = 0; i < 64; ++i)
            {
                double y = 1.0 - (2.0 * i + 1.0) / 64.0, r = Math.Sqrt(1.0 - y * y), phi = 2.399963229728653 * i;
                origins[3 * i + 0] = (float)camera.X;
                origins[3 * i + 1] = (float)camera.Y;
                origins[3 * i + 2] = (float)camera.Z;
                targets[3 * i + 0] = (float)(centre.X + 0.4 * r * Math.Cos(phi));
                targets[3 * i + 1] = (float)(centre.Y + 0.4 * y);
                targets[3 * i + 2] = (float)(centre.Z + 0.4 * r * Math.Sin(phi));
            }
            scene.ClassifyRays(origins, targets, classes);
            int visible = 0;
            for (int i = 0; i < 64; ++i) visible += classes[i] == (byte)RayClass.Visible ? 1 : 0;
            return visible / 64.0;
        }
    }
}
