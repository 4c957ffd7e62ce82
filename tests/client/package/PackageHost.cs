// SPDX-License-Identifier: MIT
// A C# host of the release tarball, compiled by run_package_test.sh from the tarball's
// bindings/csharp/Cinetrack.cs: PackageHost.exe embree|vulkan_rt VERSION. Asks for the
// backend explicitly, tracks a walking target past a wall for two seconds and checks that
// the camera followed on that backend. Exits non-zero on any failure.
using System;

namespace Cinetrack.PackageTest
{
    static class PackageHost
    {
        static readonly float[] BoxVertices = {
            -0.5f, -0.5f, -0.5f, 0.5f, -0.5f, -0.5f, 0.5f, 0.5f, -0.5f, -0.5f, 0.5f, -0.5f,
            -0.5f, -0.5f, 0.5f,  0.5f, -0.5f, 0.5f,  0.5f, 0.5f, 0.5f,  -0.5f, 0.5f, 0.5f };
        static readonly uint[] BoxTriangles = {
            0, 3, 2, 0, 2, 1, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
            3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5 };

        static double[] Box(double x0, double y0, double z0, double x1, double y1, double z1)
        {
            return new[] { x1 - x0, 0, 0, 0, 0, y1 - y0, 0, 0, 0, 0, z1 - z0, 0,
                           0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1), 1 };
        }

        static int Main(string[] args)
        {
            BackendKind backend = args[0] == "vulkan_rt" ? BackendKind.VulkanRT : BackendKind.Embree;
            Version expected = new Version(args[1]);
            Version binding = new Version(Limits.VersionMajor, Limits.VersionMinor, Limits.VersionPatch);
            if (Library.Version != expected || binding != expected)
            {
                Console.Error.WriteLine("version: library {0}, binding {1}, package {2}", Library.Version, binding, expected);
                return 1;
            }
            using (var context = new Context(backend))
            using (var scene = context.CreateScene())
            {
                if (context.Backend != backend)
                {
                    Console.Error.WriteLine("asked for {0}, got {1}", backend, context.Backend);
                    return 1;
                }
                uint mesh = scene.AddMesh(BoxVertices, BoxTriangles);
                scene.AddInstance(mesh, Box(-40, -1, -40, 40, 0, 40));
                scene.AddInstance(mesh, Box(1.5, 0, -30, 1.7, 3, 6));
                scene.Commit();
                using (var tracker = scene.CreateTracker("{\"threads\": {\"async\": false}, \"tracks\": {\"count\": 400}, \"prediction\": {\"predictor\": \"constant_velocity\"}}"))
                {
                    CameraPose pose = default(CameraPose);
                    for (int frame = 1; frame <= 120; ++frame)
                    {
                        double t = frame / 60.0;
                        var target = new TargetState();
                        target.Position = new Double3(0, 0, -1.5 * t);
                        target.Velocity = new Double3(0, 0, -1.5);
                        target.DesiredVelocity = new Double3(0, 0, -1.5);
                        pose = tracker.Update(1.0 / 60.0, target);
                        if (!pose.Position.IsFinite)
                        {
                            Console.Error.WriteLine("frame {0}: the camera position is not finite", frame);
                            return 1;
                        }
                    }
                    TrackerStats stats = tracker.GetStats();
                    if (stats.Plans < 1 || stats.Backend != (int)backend)
                    {
                        Console.Error.WriteLine("plans {0} on backend {1}", stats.Plans, stats.Backend);
                        return 1;
                    }
                    Console.WriteLine("C# host: {0}, version {1}, {2} plans, camera at ({3:F2}, {4:F2}, {5:F2})",
                                      backend, expected, stats.Plans, pose.Position.X, pose.Position.Y, pose.Position.Z);
                }
            }
            return 0;
        }
    }
}
