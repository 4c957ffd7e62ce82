// SPDX-License-Identifier: MIT
// The C# binding as a Unity script would use it: the scenario of tests/client/c_tracker_host.c
// (floor, a wall on the right, a target walking -Z at 1.5 m/s, 60 Hz for 10 s, its own
// 64-ray probe), bad input, lifetimes, and the binding's match with cinetrack.h.
//
//   mono TrackingTest.exe --header capi/include/cinetrack/cinetrack.h [--layout abi_layout]
//
// Exit status 0 only when every check passed.
using System;
using System.Collections.Generic;
using System.Diagnostics;
using System.IO;
using System.Linq;
using System.Reflection;
using System.Runtime.InteropServices;
using System.Text;
using System.Text.RegularExpressions;

namespace Cinetrack.Tests
{
    static class TrackingTest
    {
        static string header, layoutTool;

        static int Main(string[] args)
        {
            for (int i = 0; i + 1 < args.Length; i += 2)
            {
                if (args[i] == "--header") header = args[i + 1];
                else if (args[i] == "--layout") layoutTool = args[i + 1];
            }
            var run = new TestRun();
            run.Add("abi.functions", () => AbiFunctions(run));
            run.Add("abi.layout", () => AbiLayout(run));
            run.Add("version", () => VersionCheck(run));
            run.Add("tracking.walking_target_stays_in_view", () => WalkingTarget(run));
            run.Add("tracking.bad_input", () => BadInput(run));
            run.Add("tracking.viewpoints_prediction_reset", () => ViewpointsPredictionReset(run));
            run.Add("tracking.debug_draw", () => DebugDrawing(run));
            run.Add("tracking.look_input", () => LookInputTurnsTheCamera(run));
            run.Add("scene.edits_and_rays", () => SceneEdits(run));
            run.Add("lifetimes_and_log", () => Lifetimes(run));
            return run.Run();
        }

        static string HeaderText()
        {
            if (header == null) throw new InvalidOperationException("--header cinetrack.h not given");
            return Regex.Replace(File.ReadAllText(header), @"/\*.*?\*/", " ", RegexOptions.Singleline);
        }

        static void AbiFunctions(TestRun run)
        {
            var inHeader = new Dictionary<string, int>();
            foreach (Match m in Regex.Matches(HeaderText(), @"CT_API\s+[\w\s\*]+?\b(ct_\w+)\s*\(([^)]*)\)\s*;"))
            {
                string p = m.Groups[2].Value.Trim();
                inHeader[m.Groups[1].Value] = p == "" || p == "void" ? 0 : p.Split(',').Length;
            }
            run.Check(inHeader.Count >= 20, "parsed " + inHeader.Count + " functions from the header");
            var declared = new Dictionary<string, int>();
            foreach (MethodInfo method in typeof(Native).GetMethods(BindingFlags.Public | BindingFlags.Static))
            {
                if ((method.Attributes & MethodAttributes.PinvokeImpl) == 0) continue;
                var import = (DllImportAttribute)method.GetCustomAttributes(typeof(DllImportAttribute), false).FirstOrDefault();
                string entry = import != null && import.EntryPoint != null ? import.EntryPoint : method.Name;
                run.Check(import == null || import.CallingConvention == CallingConvention.Cdecl, method.Name + " is not Cdecl");
                int arity = method.GetParameters().Length;
                int seen;
                if (declared.TryGetValue(entry, out seen)) run.Check(seen == arity, entry + ": overloads differ in arity");
                declared[entry] = arity;
            }
            foreach (var f in inHeader)
            {
                int arity;
                run.Check(declared.TryGetValue(f.Key, out arity), f.Key + " is not declared in Native");
                if (declared.ContainsKey(f.Key)) run.Check(arity == f.Value, f.Key + ": " + arity + " parameters, header has " + f.Value);
            }
            foreach (var d in declared) run.Check(inHeader.ContainsKey(d.Key), d.Key + " is declared but not in the header");
            // And the library really exports each one: binding every declaration now throws
            // EntryPointNotFoundException for a missing symbol.
            foreach (MethodInfo method in typeof(Native).GetMethods(BindingFlags.Public | BindingFlags.Static))
            {
                if ((method.Attributes & MethodAttributes.PinvokeImpl) == 0) continue;
                try { Marshal.Prelink(method); }
                catch (Exception e) { run.Check(false, method.Name + " does not bind: " + e.Message); }
            }
        }

        static readonly Dictionary<string, Type> Structs = new Dictionary<string, Type> {
            { "ct_target_state", typeof(TargetState) }, { "ct_camera_pose", typeof(CameraPose) },
            { "ct_tracker_stats", typeof(TrackerStats) }, { "ct_plan_info", typeof(PlanInfo) },
            { "ct_debug_draw", typeof(DebugDraw) }, { "ct_context_desc", typeof(ContextDesc) },
            { "ct_job_system", typeof(JobSystem) }, { "ct_look_input", typeof(LookInput) } };

        static string Pascal(string snake)
        {
            var b = new StringBuilder();
            foreach (string part in snake.Split('_')) b.Append(char.ToUpperInvariant(part[0])).Append(part.Substring(1));
            return b.ToString();
        }

        static void AbiLayout(TestRun run)
        {
            // Fields, in order, as the header has them.
            var headerFields = new Dictionary<string, List<string>>();
            foreach (Match m in Regex.Matches(HeaderText(), @"typedef struct (ct_\w+) \{(.*?)\} \1;", RegexOptions.Singleline))
            {
                var names = new List<string>();
                foreach (string decl in m.Groups[2].Value.Split(';'))
                {
                    var f = Regex.Match(decl.Trim(), @"(\w+)(\[\d+\])?$");
                    if (f.Success && decl.Trim() != "") names.Add(f.Groups[1].Value);
                }
                headerFields[m.Groups[1].Value] = names;
            }
            run.Check(headerFields.Keys.OrderBy(k => k).SequenceEqual(Structs.Keys.OrderBy(k => k)),
                      "structs of the header: " + string.Join(", ", headerFields.Keys));
            foreach (var s in headerFields)
            {
                Type t;
                if (!Structs.TryGetValue(s.Key, out t)) continue;
                var mirrored = t.GetFields(BindingFlags.Public | BindingFlags.Instance).Select(f => f.Name).ToList();
                run.Check(mirrored.SequenceEqual(s.Value.Select(Pascal)),
                          s.Key + ": fields " + string.Join(",", mirrored) + " vs header " + string.Join(",", s.Value));
                foreach (var f in t.GetFields(BindingFlags.Public | BindingFlags.Instance))
                    run.Check(f.FieldType.IsValueType && !f.FieldType.IsGenericType, s.Key + "." + f.Name + " is not plain data");
            }
            // Offsets and sizes as the C compiler has them.
            if (layoutTool == null)
            {
                Console.WriteLine("  (no --layout: offsets not compared with the C compiler)");
                return;
            }
            var p = Process.Start(new ProcessStartInfo(layoutTool) { RedirectStandardOutput = true, UseShellExecute = false });
            string output = p.StandardOutput.ReadToEnd();
            p.WaitForExit();
            run.Check(p.ExitCode == 0, "abi_layout exited with " + p.ExitCode);
            int fields = 0;
            foreach (string line in output.Split('\n'))
            {
                string[] w = line.Trim().Split(' ');
                if (w.Length < 3) continue;
                Type t = Structs[w[1]];
                if (w[0] == "struct")
                {
                    run.Check(Marshal.SizeOf(t) == int.Parse(w[2]), w[1] + ": size " + Marshal.SizeOf(t) + ", C has " + w[2]);
                }
                else
                {
                    string name = Pascal(w[2]);
                    int offset = (int)Marshal.OffsetOf(t, name);
                    int size = Marshal.SizeOf(t.GetField(name).FieldType);
                    run.Check(offset == int.Parse(w[3]) && size == int.Parse(w[4]),
                              w[1] + "." + w[2] + ": offset " + offset + " size " + size + ", C has " + w[3] + " " + w[4]);
                    ++fields;
                }
            }
            run.Check(fields == headerFields.Values.Sum(l => l.Count), "abi_layout printed " + fields + " fields");
        }

        static void VersionCheck(TestRun run)
        {
            run.Check(Native.ct_version() == Limits.Version, "ct_version " + Native.ct_version() + " vs " + Limits.Version);
            Library.CheckVersion();
            var v = Library.Version;
            run.Check(v.Major == Limits.VersionMajor && v.Minor == Limits.VersionMinor && v.Build == Limits.VersionPatch,
                      "Library.Version " + v);
            var m = Regex.Match(HeaderText(), @"#define CT_VERSION_MAJOR (\d+)\s+#define CT_VERSION_MINOR (\d+)\s+#define CT_VERSION_PATCH (\d+)");
            run.Check(m.Success && int.Parse(m.Groups[1].Value) == Limits.VersionMajor &&
                      int.Parse(m.Groups[2].Value) == Limits.VersionMinor && int.Parse(m.Groups[3].Value) == Limits.VersionPatch,
                      "Limits.Version* match the header's CT_VERSION_*");
            foreach (Status s in Enum.GetValues(typeof(Status)))
                run.Check(Native.StatusName(s).StartsWith("CT_") && !Native.StatusName(s).Contains("UNKNOWN"), "status name of " + s);
        }

        static void WalkingTarget(TestRun run)
        {
            using (var context = new Context(BackendKind.Embree))
            using (var scene = context.CreateScene())
            {
                Scenario.Build(scene);
                using (var tracker = scene.CreateTracker(Scenario.Config))
                {
                    var origins = new float[64 * 3];
                    var targets = new float[64 * 3];
                    var classes = new byte[64];
                    double sum = 0;
                    int frames = 0;
                    for (int frame = 1; frame <= 600; ++frame)
                    {
                        double t = frame * Scenario.Dt;
                        var target = Scenario.Walking(t);
                        CameraPose pose = tracker.Update(Scenario.Dt, target);
                        if (!pose.Position.IsFinite)
                        {
                            run.Check(false, "frame " + frame + ": camera position is not finite");
                            return;
                        }
                        var q = pose.Orientation;
                        run.Near(Math.Sqrt(q.X * q.X + q.Y * q.Y + q.Z * q.Z + q.W * q.W), 1.0, 1e-6, "unit orientation");
                        var centre = new Double3(target.Position.X, target.Position.Y + 1.2, target.Position.Z);
                        double visibility = Scenario.Probe(scene, pose.Position, centre, origins, targets, classes);
                        if (pose.Cut != 0 || pose.CutReason != (int)CutReason.None)
                            run.Check(false, "frame " + frame + ": a cut while the target is in view");
                        if (t >= 2.0)
                        {
                            sum += visibility;
                            ++frames;
                        }
                    }
                    TrackerStats stats = tracker.GetStats();
                    PlanInfo info;
                    Double3[] points = null;
                    int count = tracker.GetPlanPolyline(ref points, out info);
                    Double3[] polyline = (points ?? new Double3[0]).Take(count).ToArray();
                    double mean = sum / frames;
                    Console.WriteLine("  plans {0}, last plan {1:F1} ms, mean visibility from 2 s on {2:F3}, plan polyline {3} points",
                                      stats.Plans, stats.LastPlanMs, mean, info.PointCount);
                    run.Check(stats.Plans >= 30, "plans " + stats.Plans);
                    run.Check(stats.Backend == (int)BackendKind.Embree, "backend " + stats.Backend);
                    run.Check(stats.Predictor == (int)PredictorKind.ConstantVelocity, "predictor " + stats.Predictor);
                    run.Near(stats.Time, 600 * Scenario.Dt, 1e-6, "tracker clock");
                    run.Check(stats.ViewGuardState <= 3 && stats.ViewGuardJumps <= stats.ViewGuardMoves,
                              "view guard state " + stats.ViewGuardState + ", jumps " + stats.ViewGuardJumps);
                    run.Check(stats.LongFrameCuts == 0 && stats.LostCameraCuts == 0 && stats.AsyncWaits == 0,
                              "no long-frame or lost-camera cut, no async wait");
                    run.Check(stats.EditorCuts == 0, "no editor cut while the target is in view");
                    string config = tracker.GetConfig();
                    run.Check(config.StartsWith("{") && config.Contains("\"horizon_s\": 5.0"),
                              "effective config " + (config.Length > 80 ? config.Substring(0, 80) : config));
                    tracker.SetConfig("{\"schedule\": {\"interval_s\": 0.5}}");
                    run.Check(tracker.GetConfig().Contains("\"interval_s\": 0.5"), "set_config applied");
                    try
                    {
                        tracker.SetConfig("{\"tracks\": {\"count\": 17}}");
                        run.Check(false, "set_config accepted a creation key");
                    }
                    catch (CinetrackException e)
                    {
                        run.Check(e.Message.Contains("tracks"), "set_config names the creation key: " + e.Message);
                    }
                    run.Check(info.HasPlan == 1, "has a plan");
                    run.Check(polyline.Length == info.PointCount && polyline.All(p => p.IsFinite), "polyline of " + polyline.Length);
                    run.Check(mean >= 0.9, "mean visibility " + mean + " < 0.9: the camera did not keep the target in view");
                }
            }
        }

        // A stick at 2 rad/s turns the view right by 2/60 rad in the first frame: the
        // camera's azimuth about the standing target's sphere centre falls by that much.
        static void LookInputTurnsTheCamera(TestRun run)
        {
            using (var context = new Context(BackendKind.Embree))
            using (var scene = context.CreateScene())
            {
                Scenario.Build(scene);
                using (var tracker = scene.CreateTracker(Scenario.Config))
                {
                    var still = TargetState.Create();
                    CameraPose pose = default(CameraPose);
                    for (int frame = 0; frame < 60; ++frame) pose = tracker.Update(Scenario.Dt, still);
                    run.Throws(() => tracker.SetLookInput(LookMode.Rate, double.NaN, 0), Status.InvalidArgument,
                               "look_input.yaw", "NaN yaw");
                    run.Throws(() => tracker.SetLookInput((LookMode)5, 0, 0), Status.InvalidArgument,
                               "look_input.mode", "unknown mode");
                    double before = Math.Atan2(pose.Position.X, pose.Position.Z);
                    tracker.SetLookInput(LookMode.Rate, 2.0, 0);
                    pose = tracker.Update(Scenario.Dt, still);
                    double turned = before - Math.Atan2(pose.Position.X, pose.Position.Z);
                    run.Near(turned, 2.0 * Scenario.Dt, 0.5 * 2.0 * Scenario.Dt, "first frame's turn");
                    TrackerStats stats = tracker.GetStats();
                    run.Check(stats.LookState == (uint)LookState.Steering, "look state " + stats.LookState);
                    run.Check(stats.LookOffsetDeg > 0, "look offset " + stats.LookOffsetDeg);
                    tracker.SetLookInput(LookMode.Rate, 0, 0);
                }
            }
        }

        static void BadInput(TestRun run)
        {
            using (var context = new Context(BackendKind.Embree))
            using (var scene = context.CreateScene())
            {
                Scenario.Build(scene);
                using (var tracker = scene.CreateTracker(Scenario.Config))
                {
                    tracker.Update(Scenario.Dt, Scenario.Walking(Scenario.Dt));
                    double before = tracker.GetStats().Time;

                    var bad = Scenario.Walking(2 * Scenario.Dt);
                    bad.Position.Y = double.NaN;
                    var e = run.Throws(() => tracker.Update(Scenario.Dt, bad), Status.InvalidArgument, "position", "NaN position");
                    if (e != null)
                    {
                        run.Check(e.StatusName == "CT_ERROR_INVALID_ARGUMENT", "status name " + e.StatusName);
                        run.Check(e.Function == "ct_tracker_update", "function " + e.Function);
                        run.Check(e.Message.Contains("position"), "exception message " + e.Message);
                    }
                    bad = Scenario.Walking(2 * Scenario.Dt);
                    bad.Velocity.X = double.PositiveInfinity;
                    run.Throws(() => tracker.Update(Scenario.Dt, bad), Status.InvalidArgument, "velocity", "infinite velocity");
                    bad = Scenario.Walking(2 * Scenario.Dt);
                    bad.YawRate = double.NaN;
                    run.Throws(() => tracker.Update(Scenario.Dt, bad), Status.InvalidArgument, "yaw_rate", "NaN yaw rate");
                    run.Throws(() => tracker.Update(-1.0, Scenario.Walking(0)), Status.InvalidArgument, "dt", "negative dt");

                    // A raw call with a struct_size too small.
                    var raw = Scenario.Walking(0);
                    raw.StructSize = 4;
                    var pose = CameraPose.Create();
                    Status s = Native.ct_tracker_update(tracker.Handle, Scenario.Dt, ref raw, ref pose);
                    run.Check(s == Status.InvalidArgument && Native.LastErrorMessage().Contains("struct_size"),
                              "small struct_size: " + s + " " + Native.LastErrorMessage());

                    // The failed calls left the tracker as it was.
                    run.Near(tracker.GetStats().Time, before, 1e-12, "clock after the failed calls");
                    CameraPose after = tracker.Update(Scenario.Dt, Scenario.Walking(2 * Scenario.Dt));
                    run.Check(after.Position.IsFinite, "tracks on after the error");
                    run.Near(tracker.GetStats().Time, before + Scenario.Dt, 1e-9, "clock after the next update");

                    run.Throws(() => scene.CreateTracker("{\"threads\": {\"async\": false}, \"trakcs\": 800}"), Status.InvalidArgument, "trakcs",
                               "unknown config key");
                    run.Throws(() => scene.CreateTracker("{\"threads\": {\"async\": fals"), Status.InvalidArgument, null, "malformed JSON");
                    run.Throws(() => scene.CreateTracker("{\"prediction\": {\"predictor\": \"psychic\"}}"), Status.InvalidArgument, "predictor",
                               "unknown predictor");
                    run.Check(tracker.Update(Scenario.Dt, Scenario.Walking(3 * Scenario.Dt)).Position.IsFinite,
                              "the tracker still works after the bad configs");
                }
            }
        }

        static void ViewpointsPredictionReset(TestRun run)
        {
            using (var context = new Context(BackendKind.Embree))
            using (var scene = context.CreateScene())
            {
                Scenario.Build(scene);
                using (var tracker = new Tracker(scene, Scenario.Config))
                {
                    PlanInfo none = tracker.GetPlan(null);
                    run.Check(none.HasPlan == 0, "no plan before the first update");
                    tracker.SetViewpoints(new[] { new Viewpoint(4, 15, 0), new Viewpoint(5, 20, 45) });
                    run.Throws(() => tracker.SetViewpoints(new[] { new Viewpoint(-1, 15, 0) }), Status.InvalidArgument,
                               "distance", "negative viewpoint distance");
                    run.Throws(() => tracker.SetViewpoints(new Viewpoint[65]), Status.InvalidArgument, "count",
                               "too many viewpoints");
                    tracker.SetPredictor(PredictorKind.Host);
                    var path = new Double3[40];
                    for (int i = 0; i < path.Length; ++i) path[i] = new Double3(0, 0, -Scenario.Speed * 0.1 * i);
                    tracker.SetPrediction(path, 0.1);
                    run.Throws(() => tracker.SetPrediction(path, 0.0), Status.InvalidArgument, null, "zero prediction step");
                    for (int frame = 1; frame <= 30; ++frame) tracker.Update(Scenario.Dt, Scenario.Walking(frame * Scenario.Dt));
                    run.Check(tracker.GetStats().Predictor == (int)PredictorKind.Host, "host predictor in use");
                    tracker.SetPredictor(PredictorKind.ConstantVelocity);
                    tracker.Reset(Scenario.Walking(0), new Double3(0, 2, 5));
                    run.Check(tracker.GetStats().Time == 0, "clock at 0 after reset");
                    run.Throws(() => tracker.Reset(Scenario.Walking(0), new Double3(0, double.NaN, 5)), Status.InvalidArgument,
                               "camera_position", "NaN camera position");
                    tracker.Reset(Scenario.Walking(0));
                    run.Check(tracker.Update(Scenario.Dt, Scenario.Walking(Scenario.Dt)).Position.IsFinite, "after reset");
                    var points = new Double3[5];
                    PlanInfo info = tracker.GetPlan(points);
                    run.Check(info.HasPlan == 1 && info.PointCount > 5 && points[4].IsFinite, "plan into a short buffer");
                }
            }
        }

        static double Distance(Double3 a, Double3 b)
        {
            double dx = a.X - b.X, dy = a.Y - b.Y, dz = a.Z - b.Z;
            return Math.Sqrt(dx * dx + dy * dy + dz * dz);
        }

        // What a Unity overlay reads: the counts, the sphere and range as configured, five
        // tracks after a plan with the cheapest the one played, six sight rays ending on
        // the sphere.
        static void DebugDrawing(TestRun run)
        {
            using (var context = new Context(BackendKind.Embree))
            using (var scene = context.CreateScene())
            {
                Scenario.Build(scene);
                const string config = "{\"threads\": {\"async\": false}, \"tracks\": {\"count\": 300, \"steps\": 40}," +
                                      " \"prediction\": {\"predictor\": \"constant_velocity\"}," +
                                      " \"target\": {\"radius_m\": 0.5, \"offset_m\": [0, 1.5, 0]}," +
                                      " \"costs\": {\"distance_range_m\": [2.5, 7]}}";
                using (var tracker = new Tracker(scene, config))
                {
                    var buffers = new DebugDrawBuffers();
                    DebugDraw none = tracker.GetDebug(buffers);
                    run.Check(none.HasPlan == 0 && none.TrackCount == 0 && none.GoalViewpoint == -1, "nothing before the first update");
                    for (int frame = 1; frame <= 30; ++frame) tracker.Update(Scenario.Dt, Scenario.Walking(frame * Scenario.Dt));
                    DebugDraw d = tracker.GetDebug(buffers);
                    run.Check(d.HasPlan == 1 && d.TrackCount == DebugDraw.BestTracks, "five tracks after a plan: " + d.TrackCount);
                    run.Check(d.PointsPerTrack == 41 && buffers.TrackPoints.Length >= 5 * 41, "steps + 1 points per track");
                    run.Check(d.ViewpointCount == 8 && d.GoalViewpoint >= 0 && d.GoalViewpoint < 8, "the default viewpoints and a goal");
                    run.Near(Distance(d.GoalPosition, buffers.Viewpoints[d.GoalViewpoint]), 0, 1e-9, "the goal is a candidate");
                    for (int t = 1; t < (int)d.TrackCount; ++t) run.Check(d.TrackCosts[t - 1] <= d.TrackCosts[t], "costs ascend");
                    var points = new Double3[41];
                    PlanInfo plan = tracker.GetPlan(points);
                    run.Near(d.TrackCosts[0], plan.Cost, 1e-12, "the cheapest is the played plan");
                    run.Near(Distance(buffers.TrackPoints[40], points[40]), 0, 1e-9, "and so is its polyline");
                    Double3 target = Scenario.Walking(30 * Scenario.Dt).Position;
                    run.Near(Distance(d.TargetCentre, new Double3(target.X, target.Y + 1.5, target.Z)), 0, 1e-12, "sphere centre");
                    run.Check(d.TargetRadius == 0.5 && d.DistanceMin == 2.5 && d.DistanceMax == 7, "sphere radius and range");
                    run.Check(d.SightRayCount == 6, "six sight rays");
                    for (int r = 0; r < (int)d.SightRayCount; ++r)
                    {
                        run.Near(Distance(buffers.SightRayPoints[2 * r + 1], d.TargetCentre), 0.5, 1e-9, "a ray ends on the sphere");
                        run.Check(buffers.SightRayClasses[r] <= (byte)RayClass.Collided, "a ray class");
                    }
                    run.Check(d.ViewGuardActive == 0 || Distance(d.ViewGuardOffset, new Double3(0, 0, 0)) > 0, "guard state");
                    var viewpoints = buffers.Viewpoints;
                    tracker.GetDebug(buffers);
                    run.Check(ReferenceEquals(viewpoints, buffers.Viewpoints), "buffers large enough are kept");
                }
            }
        }

        static byte ClassifyOne(Scene scene, float[] from, float[] to)
        {
            return scene.ClassifyRays(from, to)[0];
        }

        static void SceneEdits(TestRun run)
        {
            using (var context = new Context(BackendKind.Embree, 2))
            using (var scene = new Scene(context))
            {
                run.Check(context.Backend == BackendKind.Embree, "backend");
                uint box = scene.AddMesh(Scenario.BoxVertices, Scenario.BoxTriangles);
                run.Check(box != 0, "mesh id");
                uint instance = scene.AddInstance(box, Scenario.Box(-1, -1, -6, 1, 1, -4), InstanceFlags.Dynamic);
                scene.Commit();
                float[] o = { 0, 0, 0 }, t = { 0, 0, -10 }, inside = { 0, 0, -5 }, side = { 5, 0, 0 }, sideEnd = { 5, 0, -10 };
                run.Check(ClassifyOne(scene, o, t) == (byte)RayClass.Occluded, "occluded");
                run.Check(ClassifyOne(scene, inside, t) == (byte)RayClass.Collided, "collided");
                run.Check(ClassifyOne(scene, side, sideEnd) == (byte)RayClass.Visible, "visible");
                scene.SetTransform(instance, Scenario.Box(4, -1, -6, 6, 1, -4));
                scene.Commit();
                run.Check(ClassifyOne(scene, o, t) == (byte)RayClass.Visible, "moved away");
                run.Check(ClassifyOne(scene, side, sideEnd) == (byte)RayClass.Occluded, "moved here");
                scene.RemoveInstance(instance);
                scene.Commit();
                run.Throws(() => scene.RemoveInstance(instance), Status.NotFound, null, "removed twice");
                scene.AddInstance(box, null, InstanceFlags.NotOccluder);
                scene.Commit();
                run.Check(ClassifyOne(scene, new float[] { 0, 0, 5 }, new float[] { 0, 0, -5 }) == (byte)RayClass.Visible, "not occluder");
                run.Throws(() => scene.RemoveMesh(box), Status.InvalidState, null, "mesh in use");

                run.Throws(() => scene.AddMesh(Scenario.BoxVertices, new uint[] { 0, 1, 8 }), Status.InvalidArgument, "indices",
                           "index past the vertex count");
                run.Throws(() => scene.AddMesh(new float[] { 0, 0, 0, 1, 0, 0, 0, float.NaN, 0 }, new uint[] { 0, 1, 2 }),
                           Status.InvalidArgument, "xyz", "NaN vertex");
                run.Throws(() => scene.AddInstance(box, new double[16]), Status.InvalidArgument, "transform", "singular transform");
                run.Throws(() => scene.AddInstance(12345), Status.NotFound, "mesh_id", "unknown mesh");
                run.Throws(() => scene.ClassifyRays(new float[0], new float[0]), Status.InvalidArgument, "count", "no rays");
                run.ThrowsManaged<ArgumentException>(() => scene.AddInstance(box, new double[3]), "3-element transform");
                run.ThrowsManaged<ArgumentException>(() => scene.AddMesh(new float[4], Scenario.BoxTriangles), "4 floats");
                run.ThrowsManaged<ArgumentException>(() => scene.ClassifyRays(o, new float[6]), "unequal rays");
            }
        }

        static void Lifetimes(TestRun run)
        {
            var messages = new List<KeyValuePair<LogLevel, string>>();
            Action<LogLevel, string> log = (level, message) => messages.Add(new KeyValuePair<LogLevel, string>(level, message));
            var context = new Context(BackendKind.Embree, 0, log);
            run.Check(messages.Any(m => m.Key == LogLevel.Info && m.Value.Contains("Embree")),
                      "the context logged its backend choice: " + string.Join(" | ", messages.Select(m => m.Value)));
            var scene = context.CreateScene();
            Scenario.Build(scene);
            var tracker = scene.CreateTracker(Scenario.Config);
            // Dispose in the "wrong" order: each handle keeps its parent alive until it goes.
            context.Dispose();
            scene.Dispose();
            run.ThrowsManaged<ObjectDisposedException>(() => scene.Commit(), "a disposed scene");
            for (int frame = 1; frame <= 30; ++frame) tracker.Update(Scenario.Dt, Scenario.Walking(frame * Scenario.Dt));
            run.Check(tracker.GetStats().Plans > 0, "the tracker plans on after its scene and context were disposed");
            tracker.Dispose();
            tracker.Dispose(); // twice is fine
            run.ThrowsManaged<ObjectDisposedException>(() => tracker.GetStats(), "a disposed tracker");
            run.Check(!messages.Any(m => m.Key == LogLevel.Warning && m.Value.Contains("still owns")),
                      "no live-scene warning: the context was destroyed after its scene");

            // Handles left to the garbage collector are finalized without crashing.
            for (int i = 0; i < 3; ++i)
            {
                var c = new Context(BackendKind.Embree, 0, log);
                var s = c.CreateScene();
                s.AddMesh(Scenario.BoxVertices, Scenario.BoxTriangles);
            }
            GC.Collect();
            GC.WaitForPendingFinalizers();
            GC.Collect();
        }
    }
}
