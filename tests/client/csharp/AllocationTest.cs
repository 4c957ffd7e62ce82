// SPDX-License-Identifier: MIT
// The per-frame path of the C# binding allocates nothing on the managed heap once warm:
// what a Unity camera does every LateUpdate (a moved instance's matrix converted and
// sent, a commit, the tracker's update, the plan's polyline and the debug data for debug
// drawing, the pose converted back) runs 10,000 times while
// GC.GetAllocatedBytesForCurrentThread() must not move. First it checks that the counter
// does see a deliberate small allocation, so a counter that never moves cannot pass the
// test.
using System;

namespace Cinetrack.Tests
{
    static class AllocationTest
    {
        const int Frames = 10000;
        const int WarmUpFrames = 300;

        static int Main()
        {
            // 1. The counter registers an allocation of a few bytes.
            long before = GC.GetAllocatedBytesForCurrentThread();
            object probe = new double[4];
            long seen = GC.GetAllocatedBytesForCurrentThread() - before;
            GC.KeepAlive(probe);
            if (seen < 4 * sizeof(double))
            {
                Console.Error.WriteLine("GC.GetAllocatedBytesForCurrentThread() did not see a 32-byte array (+{0} bytes): it cannot prove anything", seen);
                return 1;
            }
            Console.WriteLine("a deliberate double[4] registers as {0} bytes", seen);

            using (var context = new Context(BackendKind.Embree, 1))
            using (var scene = context.CreateScene())
            {
                Scenario.Build(scene);
                uint door = scene.AddInstance(scene.AddMesh(Scenario.BoxVertices, Scenario.BoxTriangles),
                                              Scenario.Box(-1, 0, -20, 1, 2, -19.8), InstanceFlags.Dynamic);
                scene.Commit();
                using (var tracker = scene.CreateTracker("{\"threads\": {\"async\": false}, \"tracks\": {\"count\": 200}, \"prediction\": {\"predictor\": \"constant_velocity\"}}"))
                {
                    // Buffers a host keeps for as long as the tracker lives.
                    var unityMatrix = Scenario.Box(-1, 0, -20, 1, 2, -19.8);
                    var transform = new double[16];
                    Double3[] polyline = null;
                    var debugBuffers = new DebugDrawBuffers();
                    var target = new TargetState();
                    double sink = 0;
                    long allocatedFrom = 0;
                    int plansBefore = 0;
                    for (int frame = 1; frame <= WarmUpFrames + Frames; ++frame)
                    {
                        if (frame == WarmUpFrames + 1)
                        {
                            plansBefore = (int)tracker.GetStats().Plans;
                            allocatedFrom = GC.GetAllocatedBytesForCurrentThread();
                        }
                        double t = frame * Scenario.Dt;
                        // The door slides: its Unity matrix changes and is converted in place.
                        unityMatrix[12] = Math.Sin(t);
                        UnityConversion.MatrixToCinetrack(unityMatrix, transform);
                        scene.SetTransform(door, transform);
                        scene.Commit();

                        target.Position = new Double3(Math.Sin(0.3 * t), 0, -Scenario.Speed * (t % 20.0));
                        target.Velocity = new Double3(0, 0, -Scenario.Speed);
                        target.DesiredVelocity = target.Velocity;
                        CameraPose pose = tracker.Update(Scenario.Dt, target);
                        Double3 position;
                        Double4 rotation;
                        Double3 lookAt;
                        UnityConversion.PoseToUnity(pose, out position, out rotation, out lookAt);
                        PlanInfo info;
                        int points = tracker.GetPlanPolyline(ref polyline, out info);
                        DebugDraw debug = tracker.GetDebug(debugBuffers);
                        sink += position.X + rotation.W + lookAt.Y + points + debug.TrackCount;
                    }
                    long allocated = GC.GetAllocatedBytesForCurrentThread() - allocatedFrom;
                    int plans = (int)tracker.GetStats().Plans - plansBefore;
                    Console.WriteLine("{0} frames, {1} plans, {2} polyline points: {3} bytes allocated (checksum {4:F3})",
                                      Frames, plans, polyline == null ? 0 : polyline.Length, allocated, sink);
                    if (plans < 100)
                    {
                        Console.Error.WriteLine("only {0} plans in {1} frames: the tracker did not work", plans, Frames);
                        return 1;
                    }
                    if (allocated != 0)
                    {
                        Console.Error.WriteLine("the per-frame path allocated {0} bytes over {1} frames ({2:F1} per frame)",
                                                allocated, Frames, (double)allocated / Frames);
                        return 1;
                    }
                }
            }
            return 0;
        }
    }
}
