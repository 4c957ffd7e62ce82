// SPDX-License-Identifier: MIT
// cinetrack for C#: P/Invoke declarations of the C ABI (capi/include/cinetrack/cinetrack.h)
// and small IDisposable wrappers. This is how a Unity script (or any .NET / Mono host) calls
// the native plugin: [DllImport("cinetrack")] resolves to libcinetrack.so, cinetrack.dll or
// libcinetrack.dylib.
//
// Every struct is blittable: [StructLayout(LayoutKind.Sequential)], only fixed-width
// numbers, fixed-size C arrays as nested structs of doubles (Double3, Double4), pointers as
// IntPtr. No unsafe code, so Unity needs no "Allow unsafe code". Handles are SafeHandles: a
// scene keeps its context alive and a tracker its scene, so Dispose() may come in any order.
// An error status throws CinetrackException with the status and ct_last_error_message().
//
// Conventions are the library's: right-handed, +Y up, metres, seconds, 4x4 matrices
// column-major (16 doubles). For Unity's frame use CinetrackUnity.cs. Threads: one handle
// is used by one thread at a time.
//
// Compiles with C# 6 (mcs, Unity's compiler): csc/mcs Cinetrack.cs (no -unsafe needed).
using System;
using System.Runtime.InteropServices;
using System.Text;

namespace Cinetrack
{
    public enum Status : int
    {
        Ok = 0,
        InvalidArgument = -1,
        NotFound = -2,
        OutOfMemory = -3,
        BackendUnavailable = -4,
        DeviceLost = -5,
        InvalidState = -6,
        Internal = -7,
    }

    public enum BackendKind : int
    {
        Auto = 0,
        Embree = 1,
        VulkanRT = 2,
    }

    public enum LogLevel : int
    {
        Debug = 0,
        Info = 1,
        Warning = 2,
        Error = 3,
    }

    /// <summary>One byte per ray in ct_scene_classify_rays' output.</summary>
    public enum RayClass : byte
    {
        Visible = 0,
        Occluded = 1,
        Collided = 2,
    }

    public enum PredictorKind : int
    {
        Bullet = 0,
        Host = 1,
        ConstantVelocity = 2,
    }

    /// <summary>ct_cut_reason: why a frame starts a new shot (CameraPose.CutReason).</summary>
    public enum CutReason : int
    {
        None = 0,
        Editor = 1,
        Teleport = 2,
        LongFrame = 3,
        LostCamera = 4,
    }

    /// <summary>ct_look_mode: how a LookInput's values are read.</summary>
    public enum LookMode : int
    {
        Rate = 0,   // a stick: rad/s, held until the next call
        Delta = 1,  // a mouse: rad, added up until an update spends them
    }

    /// <summary>ct_look_state (TrackerStats.LookState).</summary>
    public enum LookState : uint
    {
        Off = 0,
        Steering = 1,
        Recentering = 2,
    }

    [Flags]
    public enum InstanceFlags : uint
    {
        None = 0,
        /// <summary>Moves often: kept out of the static structure.</summary>
        Dynamic = 0x1,
        /// <summary>Never hit by any ray (flag the target's own mesh).</summary>
        NotOccluder = 0x2,
    }

    /// <summary>The header's #define constants.</summary>
    public static class Limits
    {
        public const int VersionMajor = 0;
        public const int VersionMinor = 2;
        public const int VersionPatch = 0;
        public const uint Version = (VersionMajor << 22) | (VersionMinor << 12) | VersionPatch;
        public const uint MaxMeshVertices = 1u << 26;
        public const uint MaxMeshTriangles = 1u << 26;
        public const uint MaxRaysPerCall = 1u << 26;
        public const double MaxCoordinate = 1e7;
        public const uint MaxWorkerThreads = 1024;
        public const uint MaxViewpoints = 64;
        public const uint MaxPredictionPoints = 1u << 20;

        public static uint MakeVersion(uint major, uint minor, uint patch)
        {
            return (major << 22) | (minor << 12) | patch;
        }
    }

    /// <summary>double[3] of the C structs.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Double3
    {
        public double X, Y, Z;

        public Double3(double x, double y, double z) { X = x; Y = y; Z = z; }

        public double this[int i]
        {
            get { switch (i) { case 0: return X; case 1: return Y; case 2: return Z; } throw new IndexOutOfRangeException(); }
            set { switch (i) { case 0: X = value; return; case 1: Y = value; return; case 2: Z = value; return; } throw new IndexOutOfRangeException(); }
        }

        public bool IsFinite { get { return Finite(X) && Finite(Y) && Finite(Z); } }

        static bool Finite(double v) { return !double.IsNaN(v) && !double.IsInfinity(v); }

        public override string ToString() { return string.Format("({0:F3}, {1:F3}, {2:F3})", X, Y, Z); }
    }

    /// <summary>double[4] of the C structs (a quaternion x, y, z, w, or four scales).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Double4
    {
        public double X, Y, Z, W;

        public Double4(double x, double y, double z, double w) { X = x; Y = y; Z = z; W = w; }

        public double this[int i]
        {
            get { switch (i) { case 0: return X; case 1: return Y; case 2: return Z; case 3: return W; } throw new IndexOutOfRangeException(); }
            set { switch (i) { case 0: X = value; return; case 1: Y = value; return; case 2: Z = value; return; case 3: W = value; return; } throw new IndexOutOfRangeException(); }
        }

        public override string ToString() { return string.Format("({0:F3}, {1:F3}, {2:F3}, {3:F3})", X, Y, Z, W); }
    }

    /// <summary>double[5] of ct_debug_draw.track_costs (CT_DEBUG_BEST_TRACKS).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Double5
    {
        public double A, B, C, D, E;

        public double this[int i]
        {
            get { switch (i) { case 0: return A; case 1: return B; case 2: return C; case 3: return D; case 4: return E; } throw new IndexOutOfRangeException(); }
        }
    }

    /// <summary>One goal viewpoint for ct_tracker_set_viewpoints (3 doubles, blittable).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct Viewpoint
    {
        /// <summary>Metres, &gt; 0.</summary>
        public double Distance;
        /// <summary>Degrees in (-90, 90) above the target's horizontal plane.</summary>
        public double ElevationDeg;
        /// <summary>Degrees about +Y, 0 = straight behind the target, positive = to its right.</summary>
        public double AzimuthDeg;

        public Viewpoint(double distance, double elevationDeg, double azimuthDeg)
        {
            Distance = distance; ElevationDeg = elevationDeg; AzimuthDeg = azimuthDeg;
        }
    }

    /// <summary>ct_look_input: the player's look request. Positive yaw turns the view right,
    /// positive pitch raises the camera, positive zoom (a natural log) moves it out.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct LookInput
    {
        public uint StructSize;
        public int Mode;  // a LookMode
        public double Yaw;
        public double Pitch;
        public double Zoom;

        public static readonly uint Size = (uint)Marshal.SizeOf(typeof(LookInput));
        public static LookInput Create() { var s = new LookInput(); s.StructSize = Size; return s; }
    }

    /// <summary>ct_target_state. The wrappers set StructSize; for Native calls use Create().</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct TargetState
    {
        public uint StructSize;
        public int Behavior;
        public Double3 Position;
        public Double3 Velocity;
        public Double3 DesiredVelocity;
        public double YawRate;

        public static readonly uint Size = (uint)Marshal.SizeOf(typeof(TargetState));
        public static TargetState Create() { var s = new TargetState(); s.StructSize = Size; return s; }
    }

    /// <summary>ct_camera_pose: Orientation is a unit quaternion (x, y, z, w) looking along local -Z.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct CameraPose
    {
        public uint StructSize;
        public uint Reserved;
        public Double3 Position;
        public Double4 Orientation;
        public Double3 LookAt;
        public double Visibility;
        /// <summary>1 when the tracker cut on its own in this update: the frame starts a new shot.</summary>
        public uint Cut;
        /// <summary>Why the frame starts a new shot, a CutReason (None when Cut is 0).</summary>
        public int CutReason;

        public static readonly uint Size = (uint)Marshal.SizeOf(typeof(CameraPose));
        public static CameraPose Create() { var s = new CameraPose(); s.StructSize = Size; return s; }
    }

    /// <summary>ct_tracker_stats.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct TrackerStats
    {
        public uint StructSize;
        public int Backend;
        public ulong Plans;
        public ulong DroppedPlans;
        public ulong FailedPlans;
        public ulong LastPlanRays;
        public double LastPlanMs;
        public double ExpectedLatencyMs;
        public double Time;
        public double BestCost;
        public double CostOcclusion;
        public double CostCollision;
        public double CostDistanceRange;
        public double CostViewAngle;
        public double CostDistanceChange;
        public double CostTransition;
        public double MeanCostOfFiveBest;
        public Double4 Scales;
        public Double4 FailRatio;
        public int GoalViewpoint;
        public int Predictor;
        public uint PlanInFlight;
        public uint PredictorFallback;
        public ulong TeleportCuts;
        public ulong LongFrameCuts;
        public ulong LostCameraCuts;
        public ulong AsyncWaits;
        public ulong EditorCuts;
        public ulong ViewGuardMoves;
        public ulong ViewGuardJumps;
        public uint ViewGuardState;
        public uint ReservedGuard;
        public uint LookState;  // a LookState
        public uint LookBlocked;
        public double LookOffsetDeg;

        public static readonly uint Size = (uint)Marshal.SizeOf(typeof(TrackerStats));
        public static TrackerStats Create() { var s = new TrackerStats(); s.StructSize = Size; return s; }
    }

    /// <summary>ct_plan_info.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct PlanInfo
    {
        public uint StructSize;
        public uint HasPlan;
        public double StartTime;
        public double Horizon;
        public Double3 Goal;
        public uint TrackIndex;
        public int GoalViewpoint;
        public uint PointCount;
        public uint Reserved;
        public double Cost;

        public static readonly uint Size = (uint)Marshal.SizeOf(typeof(PlanInfo));
        public static PlanInfo Create() { var s = new PlanInfo(); s.StructSize = Size; return s; }
    }

    /// <summary>ct_debug_draw: what the tracker keeps for debug drawing. The buffer fields
    /// are pointers to caller-owned memory; Tracker.GetDebug fills them from
    /// DebugDrawBuffers.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct DebugDraw
    {
        public const int BestTracks = 5;  // CT_DEBUG_BEST_TRACKS

        public uint StructSize;
        public uint HasPlan;
        public IntPtr ViewpointPositions;
        public IntPtr TrackPoints;
        public IntPtr SightRayPoints;
        public IntPtr SightRayClasses;
        public uint ViewpointCapacity;
        public uint TrackPointCapacity;
        public uint SightRayCapacity;
        public uint ViewpointCount;
        public int GoalViewpoint;
        public uint TrackCount;
        public uint PointsPerTrack;
        public uint SightRayCount;
        public Double5 TrackCosts;
        public Double3 GoalPosition;
        public Double3 TargetCentre;
        public double TargetRadius;
        public double DistanceMin;
        public double DistanceMax;
        public Double3 ViewGuardOffset;
        public uint ViewGuardActive;
        public uint Reserved;

        public static readonly uint Size = (uint)Marshal.SizeOf(typeof(DebugDraw));
        public static DebugDraw Create() { var s = new DebugDraw(); s.StructSize = Size; return s; }
    }

    /// <summary>The arrays Tracker.GetDebug writes into, grown only when the tracker has
    /// more to give than they hold, so that a host drawing every frame allocates nothing
    /// once they have their size. Tracks: TrackCount polylines of PointsPerTrack points,
    /// one after the other, cheapest first. Sight rays: origin and end per ray.</summary>
    public sealed class DebugDrawBuffers
    {
        public Double3[] Viewpoints = new Double3[0];
        public Double3[] TrackPoints = new Double3[0];
        public Double3[] SightRayPoints = new Double3[0];
        public byte[] SightRayClasses = new byte[0];
    }

    /// <summary>ct_context_desc. LogCallback is a function pointer (see Context for a managed one).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct ContextDesc
    {
        public uint StructSize;
        public int Backend;
        public uint WorkerThreads;
        public IntPtr LogCallback;
        public IntPtr LogUserData;
        public ulong SceneMemoryLimitBytes;
        /// <summary>A const ct_job_system*, or IntPtr.Zero for cinetrack's own threads.</summary>
        public IntPtr JobSystem;

        public static readonly uint Size = (uint)Marshal.SizeOf(typeof(ContextDesc));
        public static ContextDesc Create() { var s = new ContextDesc(); s.StructSize = Size; return s; }
    }

    /// <summary>ct_job_system: a host's job system. RunTasks and StartJob are function
    /// pointers (ct_run_tasks_fn, ct_start_job_fn) that must stay valid for the context's life.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct JobSystem
    {
        public uint StructSize;
        public uint Concurrency;
        public IntPtr RunTasks;
        public IntPtr StartJob;
        public IntPtr UserData;

        public static readonly uint Size = (uint)Marshal.SizeOf(typeof(JobSystem));
        public static JobSystem Create() { var s = new JobSystem(); s.StructSize = Size; return s; }
    }

    /// <summary>void (*ct_log_callback)(void* user_data, ct_log_level level, const char* message).</summary>
    [UnmanagedFunctionPointer(CallingConvention.Cdecl)]
    public delegate void NativeLogCallback(IntPtr userData, LogLevel level, IntPtr message);

    /// <summary>Unity's IL2CPP needs reverse-P/Invoke callbacks to be static methods marked
    /// with an attribute of this name; Mono and .NET ignore it.</summary>
    [AttributeUsage(AttributeTargets.Method)]
    public sealed class MonoPInvokeCallbackAttribute : Attribute
    {
        public MonoPInvokeCallbackAttribute(Type delegateType) { DelegateType = delegateType; }
        public Type DelegateType { get; private set; }
    }

    /// <summary>An error status from the library.</summary>
    public class CinetrackException : Exception
    {
        public Status Status { get; private set; }
        /// <summary>ct_status_name(status), e.g. "CT_ERROR_INVALID_ARGUMENT".</summary>
        public string StatusName { get; private set; }
        /// <summary>ct_last_error_message(): the reason, naming the argument.</summary>
        public string NativeMessage { get; private set; }
        /// <summary>The ct_* function that failed.</summary>
        public string Function { get; private set; }

        public CinetrackException(Status status, string statusName, string nativeMessage, string function)
            : base(function + ": " + statusName + ": " + nativeMessage)
        {
            Status = status;
            StatusName = statusName;
            NativeMessage = nativeMessage;
            Function = function;
        }
    }

    /// <summary>The raw C ABI, one declaration per function of cinetrack.h. Status-returning
    /// functions return it unchecked; pass the result to Native.Check to throw.</summary>
    public static class Native
    {
        public const string Library = "cinetrack";

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern uint ct_version();

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr ct_last_error_message();

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr ct_status_name(Status status);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_context_create(ref ContextDesc desc, out ContextHandle context);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_context_backend(ContextHandle context, out BackendKind kind);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern void ct_context_destroy(IntPtr context);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_scene_create(ContextHandle context, out SceneHandle scene);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_scene_add_mesh(SceneHandle scene, float[] xyz, uint vertexCount,
                                                      uint[] indices, uint triangleCount, out uint meshId);

        /// <summary>The same entry point for native memory (a Unity NativeArray's pointer).</summary>
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl, EntryPoint = "ct_scene_add_mesh")]
        public static extern Status ct_scene_add_mesh_ptr(SceneHandle scene, IntPtr xyz, uint vertexCount,
                                                          IntPtr indices, uint triangleCount, out uint meshId);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_scene_remove_mesh(SceneHandle scene, uint meshId);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_scene_add_instance(SceneHandle scene, uint meshId, double[] transform16,
                                                          InstanceFlags flags, out uint instanceId);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_scene_set_transform(SceneHandle scene, uint instanceId, double[] transform16);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_scene_set_instance_velocity(SceneHandle scene, uint instanceId,
                                                                   double[] linearVelocity3,
                                                                   double[] angularVelocity3);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_scene_remove_instance(SceneHandle scene, uint instanceId);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_scene_commit(SceneHandle scene);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_scene_classify_rays(SceneHandle scene, float[] origins, float[] targets,
                                                           uint count, [Out] byte[] classesOut);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl, EntryPoint = "ct_scene_classify_rays")]
        public static extern Status ct_scene_classify_rays_ptr(SceneHandle scene, IntPtr origins, IntPtr targets,
                                                               uint count, IntPtr classesOut);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern void ct_scene_destroy(IntPtr scene);

        /// <summary>configJson: UTF-8 bytes ending in 0, or null for all defaults.</summary>
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_tracker_create(SceneHandle scene, byte[] configJson, out TrackerHandle tracker);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_tracker_set_viewpoints(TrackerHandle tracker, Viewpoint[] viewpoints, uint count);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_tracker_reset(TrackerHandle tracker, ref TargetState target,
                                                     double[] cameraPositionOrNull);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_tracker_update(TrackerHandle tracker, double dt, ref TargetState target,
                                                      ref CameraPose outPose);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_tracker_set_prediction(TrackerHandle tracker, Double3[] positions, uint count,
                                                              double stepS);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_tracker_set_predictor(TrackerHandle tracker, PredictorKind predictor);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_tracker_set_look_input(TrackerHandle tracker, ref LookInput input);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_tracker_get_stats(TrackerHandle tracker, ref TrackerStats outStats);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_tracker_get_plan(TrackerHandle tracker, ref PlanInfo outPlan,
                                                        Double3[] positionsOut, uint capacity);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_tracker_get_debug(TrackerHandle tracker, ref DebugDraw debug);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_tracker_get_config(TrackerHandle tracker, byte[] buffer, UIntPtr capacity,
                                                          out UIntPtr length);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern Status ct_tracker_set_config(TrackerHandle tracker, byte[] json);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern void ct_tracker_destroy(IntPtr tracker);

        /// <summary>A const char* from the library (UTF-8, NUL-terminated) as a string.</summary>
        public static string Utf8(IntPtr text)
        {
            if (text == IntPtr.Zero) return "";
            int length = 0;
            while (Marshal.ReadByte(text, length) != 0) ++length;
            var bytes = new byte[length];
            Marshal.Copy(text, bytes, 0, length);
            return Encoding.UTF8.GetString(bytes);
        }

        /// <summary>UTF-8 bytes with the terminating 0, for const char* parameters.</summary>
        public static byte[] Utf8Z(string text)
        {
            if (text == null) return null;
            var bytes = new byte[Encoding.UTF8.GetByteCount(text) + 1];
            Encoding.UTF8.GetBytes(text, 0, text.Length, bytes, 0);
            return bytes;
        }

        public static string StatusName(Status status) { return Utf8(ct_status_name(status)); }

        public static string LastErrorMessage() { return Utf8(ct_last_error_message()); }

        /// <summary>Throws CinetrackException unless status is Ok. Call it right after the call
        /// that returned status, on the same thread (the message is per thread).</summary>
        public static void Check(Status status, string function)
        {
            if (status == Status.Ok) return;
            string message = LastErrorMessage();
            throw new CinetrackException(status, StatusName(status), message, function);
        }
    }

    // ---- Handles ------------------------------------------------------------------------

    /// <summary>Base of the handle classes: a pointer owned once, released once.</summary>
    public abstract class CinetrackHandle : SafeHandle
    {
        SafeHandle parent;

        protected CinetrackHandle() : base(IntPtr.Zero, true) { }

        public override bool IsInvalid { get { return handle == IntPtr.Zero; } }

        /// <summary>Keeps parent alive (not destroyed) until this handle is released.</summary>
        internal void HoldParent(SafeHandle owner)
        {
            bool added = false;
            owner.DangerousAddRef(ref added);
            if (added) parent = owner;
        }

        protected abstract void Destroy(IntPtr pointer);

        protected override bool ReleaseHandle()
        {
            Destroy(handle);
            if (parent != null)
            {
                parent.DangerousRelease();
                parent = null;
            }
            return true;
        }
    }

    public sealed class ContextHandle : CinetrackHandle
    {
        internal GCHandle LogSink; // the managed log target behind log_user_data
        public ContextHandle() { }
        protected override void Destroy(IntPtr pointer)
        {
            Native.ct_context_destroy(pointer);
            // Only now: the library may log through the context until it is destroyed, and
            // scenes hold this handle open until they are gone.
            if (LogSink.IsAllocated) LogSink.Free();
        }
    }

    public sealed class SceneHandle : CinetrackHandle
    {
        public SceneHandle() { }
        protected override void Destroy(IntPtr pointer) { Native.ct_scene_destroy(pointer); }
    }

    public sealed class TrackerHandle : CinetrackHandle
    {
        public TrackerHandle() { }
        protected override void Destroy(IntPtr pointer) { Native.ct_tracker_destroy(pointer); }
    }

    // ---- Wrappers -----------------------------------------------------------------------

    /// <summary>The library as a whole.</summary>
    public static class Library
    {
        /// <summary>The library's version (major, minor, patch).</summary>
        public static Version Version
        {
            get
            {
                uint v = Native.ct_version();
                return new Version((int)(v >> 22), (int)((v >> 12) & 0x3FF), (int)(v & 0xFFF));
            }
        }

        /// <summary>Throws unless the loaded library fits the header these bindings mirror:
        /// same major, library minor not older (and, while the major is 0, the same minor).</summary>
        public static void CheckVersion()
        {
            Version v = Version;
            if (v.Major != Limits.VersionMajor || v.Minor < Limits.VersionMinor ||
                (v.Major == 0 && v.Minor != Limits.VersionMinor))
                throw new InvalidOperationException(string.Format(
                    "the cinetrack library is version {0} but these bindings mirror the header of {1}.{2}.{3}",
                    v, Limits.VersionMajor, Limits.VersionMinor, Limits.VersionPatch));
        }
    }

    /// <summary>A context: the backend and worker threads shared by its scenes and trackers.</summary>
    public sealed class Context : IDisposable
    {
        readonly ContextHandle handle;
        bool disposed;
        static readonly NativeLogCallback logThunk = LogThunk; // kept alive for the process
        static readonly IntPtr logThunkPointer = Marshal.GetFunctionPointerForDelegate(logThunk);

        /// <param name="backend">Auto picks a ray-tracing GPU if present, else Embree.</param>
        /// <param name="workerThreads">0 = all cores.</param>
        /// <param name="log">Called on the calling thread inside the call that logs; may be null.</param>
        public Context(BackendKind backend = BackendKind.Auto, uint workerThreads = 0,
                       Action<LogLevel, string> log = null)
        {
            Library.CheckVersion();
            var desc = ContextDesc.Create();
            desc.Backend = (int)backend;
            desc.WorkerThreads = workerThreads;
            GCHandle sink = default(GCHandle);
            if (log != null)
            {
                sink = GCHandle.Alloc(log);
                desc.LogCallback = logThunkPointer;
                desc.LogUserData = GCHandle.ToIntPtr(sink);
            }
            ContextHandle created;
            Status status = Native.ct_context_create(ref desc, out created);
            if (status != Status.Ok)
            {
                string message = Native.LastErrorMessage();
                if (sink.IsAllocated) sink.Free();
                throw new CinetrackException(status, Native.StatusName(status), message, "ct_context_create");
            }
            created.LogSink = sink;
            handle = created;
        }

        [MonoPInvokeCallback(typeof(NativeLogCallback))]
        static void LogThunk(IntPtr userData, LogLevel level, IntPtr message)
        {
            try
            {
                var log = GCHandle.FromIntPtr(userData).Target as Action<LogLevel, string>;
                if (log != null) log(level, Native.Utf8(message));
            }
            catch (Exception e)
            {
                // Never let an exception unwind through native frames.
                try { Console.Error.WriteLine("cinetrack: log callback threw " + e); } catch { }
            }
        }

        /// <summary>The native handle; ObjectDisposedException once this object is disposed.</summary>
        public ContextHandle Handle
        {
            get
            {
                if (disposed || handle.IsClosed) throw new ObjectDisposedException("Context");
                return handle;
            }
        }

        /// <summary>The backend the context runs on (never Auto).</summary>
        public BackendKind Backend
        {
            get
            {
                BackendKind kind;
                Native.Check(Native.ct_context_backend(Handle, out kind), "ct_context_backend");
                return kind;
            }
        }

        public Scene CreateScene() { return new Scene(this); }

        /// <summary>Releases the handle; scenes made from it keep the context alive until they go.</summary>
        public void Dispose()
        {
            disposed = true;
            handle.Dispose();
        }
    }

    /// <summary>A scene: meshes (geometry only) placed in the world by instances.</summary>
    public sealed class Scene : IDisposable
    {
        readonly SceneHandle handle;
        bool disposed;
        static readonly double[] identity = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 };

        public Scene(Context context)
        {
            SceneHandle created;
            Native.Check(Native.ct_scene_create(context.Handle, out created), "ct_scene_create");
            created.HoldParent(context.Handle);
            handle = created;
        }

        /// <summary>The native handle; ObjectDisposedException once this object is disposed.</summary>
        public SceneHandle Handle
        {
            get
            {
                if (disposed || handle.IsClosed) throw new ObjectDisposedException("Scene");
                return handle;
            }
        }

        /// <summary>xyz: 3 floats per vertex (metres). indices: 3 per triangle, counter-clockwise
        /// seen from outside (from a Unity mesh, use UnityConversion which reverses them).</summary>
        public uint AddMesh(float[] xyz, uint[] indices)
        {
            if (xyz == null) throw new ArgumentNullException("xyz");
            if (indices == null) throw new ArgumentNullException("indices");
            if (xyz.Length % 3 != 0) throw new ArgumentException("xyz: length " + xyz.Length + " is not a multiple of 3", "xyz");
            if (indices.Length % 3 != 0)
                throw new ArgumentException("indices: length " + indices.Length + " is not a multiple of 3", "indices");
            uint id;
            Native.Check(Native.ct_scene_add_mesh(Handle, xyz, (uint)(xyz.Length / 3), indices, (uint)(indices.Length / 3), out id),
                         "ct_scene_add_mesh");
            return id;
        }

        /// <summary>The same from native memory (e.g. NativeArray.GetUnsafeReadOnlyPtr()).</summary>
        public uint AddMesh(IntPtr xyz, uint vertexCount, IntPtr indices, uint triangleCount)
        {
            uint id;
            Native.Check(Native.ct_scene_add_mesh_ptr(Handle, xyz, vertexCount, indices, triangleCount, out id),
                         "ct_scene_add_mesh");
            return id;
        }

        public void RemoveMesh(uint meshId)
        {
            Native.Check(Native.ct_scene_remove_mesh(Handle, meshId), "ct_scene_remove_mesh");
        }

        /// <summary>transform16: column-major 4x4, or null for the identity.</summary>
        public uint AddInstance(uint meshId, double[] transform16 = null, InstanceFlags flags = InstanceFlags.None)
        {
            uint id;
            Native.Check(Native.ct_scene_add_instance(Handle, meshId, Matrix(transform16), flags, out id),
                         "ct_scene_add_instance");
            return id;
        }

        public void SetTransform(uint instanceId, double[] transform16)
        {
            Native.Check(Native.ct_scene_set_transform(Handle, instanceId, Matrix(transform16)), "ct_scene_set_transform");
        }

        /// <summary>A DYNAMIC instance's velocity (m/s; rad/s about its origin, null for
        /// none), which the following commits carry it on at for motion prediction.</summary>
        public void SetInstanceVelocity(uint instanceId, double[] linearVelocity3, double[] angularVelocity3 = null)
        {
            if (linearVelocity3 == null || linearVelocity3.Length != 3)
                throw new ArgumentException("linearVelocity3: expected 3 doubles", "linearVelocity3");
            if (angularVelocity3 != null && angularVelocity3.Length != 3)
                throw new ArgumentException("angularVelocity3: expected 3 doubles", "angularVelocity3");
            Native.Check(Native.ct_scene_set_instance_velocity(Handle, instanceId, linearVelocity3, angularVelocity3),
                         "ct_scene_set_instance_velocity");
        }

        public void RemoveInstance(uint instanceId)
        {
            Native.Check(Native.ct_scene_remove_instance(Handle, instanceId), "ct_scene_remove_instance");
        }

        public void Commit() { Native.Check(Native.ct_scene_commit(Handle), "ct_scene_commit"); }

        /// <summary>Rays origins[i] -> targets[i] (3 floats each) against the last commit.
        /// classesOut (one byte per ray, cast to RayClass) is allocated when null.</summary>
        public byte[] ClassifyRays(float[] origins, float[] targets, byte[] classesOut = null)
        {
            if (origins == null) throw new ArgumentNullException("origins");
            if (targets == null) throw new ArgumentNullException("targets");
            if (origins.Length % 3 != 0 || origins.Length != targets.Length)
                throw new ArgumentException("origins and targets must hold the same number of xyz triples");
            int count = origins.Length / 3;
            if (classesOut == null) classesOut = new byte[Math.Max(count, 1)];
            if (classesOut.Length < count) throw new ArgumentException("classesOut: shorter than the ray count", "classesOut");
            Native.Check(Native.ct_scene_classify_rays(Handle, origins, targets, (uint)count, classesOut),
                         "ct_scene_classify_rays");
            return classesOut;
        }

        public Tracker CreateTracker(string configJson = null) { return new Tracker(this, configJson); }

        /// <summary>Releases the handle; trackers made on it keep the scene alive until they go.</summary>
        public void Dispose()
        {
            disposed = true;
            handle.Dispose();
        }

        static double[] Matrix(double[] transform16)
        {
            if (transform16 == null) return identity;
            if (transform16.Length != 16)
                throw new ArgumentException("transform16: expected 16 doubles (column-major 4x4), got " + transform16.Length,
                                            "transform16");
            return transform16;
        }
    }

    /// <summary>Plans camera tracks through a scene and gives the camera pose every frame.</summary>
    public sealed class Tracker : IDisposable
    {
        readonly TrackerHandle handle;
        bool disposed;

        /// <param name="configJson">A JSON object overriding defaults (docs/CONFIG.md), or null.</param>
        public Tracker(Scene scene, string configJson = null)
        {
            TrackerHandle created;
            Native.Check(Native.ct_tracker_create(scene.Handle, Native.Utf8Z(configJson), out created), "ct_tracker_create");
            created.HoldParent(scene.Handle);
            handle = created;
        }

        /// <summary>The native handle; ObjectDisposedException once this object is disposed.</summary>
        public TrackerHandle Handle
        {
            get
            {
                if (disposed || handle.IsClosed) throw new ObjectDisposedException("Tracker");
                return handle;
            }
        }

        /// <summary>Advances the clock by dt seconds; returns the camera pose for the new time.
        /// StructSize of target is set here. No allocation.</summary>
        public CameraPose Update(double dt, TargetState target)
        {
            target.StructSize = TargetState.Size;
            var pose = CameraPose.Create();
            Native.Check(Native.ct_tracker_update(Handle, dt, ref target, ref pose), "ct_tracker_update");
            return pose;
        }

        public void Reset(TargetState target)
        {
            target.StructSize = TargetState.Size;
            Native.Check(Native.ct_tracker_reset(Handle, ref target, null), "ct_tracker_reset");
        }

        public void Reset(TargetState target, Double3 cameraPosition)
        {
            target.StructSize = TargetState.Size;
            var camera = new[] { cameraPosition.X, cameraPosition.Y, cameraPosition.Z };
            Native.Check(Native.ct_tracker_reset(Handle, ref target, camera), "ct_tracker_reset");
        }

        public TrackerStats GetStats()
        {
            var stats = TrackerStats.Create();
            Native.Check(Native.ct_tracker_get_stats(Handle, ref stats), "ct_tracker_get_stats");
            return stats;
        }

        /// <summary>The effective configuration, defaults included, as JSON text
        /// (ct_tracker_get_config; allocates).</summary>
        public string GetConfig()
        {
            UIntPtr length;
            Native.Check(Native.ct_tracker_get_config(Handle, null, UIntPtr.Zero, out length), "ct_tracker_get_config");
            var buffer = new byte[(int)length.ToUInt64()];
            Native.Check(Native.ct_tracker_get_config(Handle, buffer, length, out length), "ct_tracker_get_config");
            return Encoding.UTF8.GetString(buffer, 0, buffer.Length - 1);
        }

        /// <summary>Changes run-time settings (ct_tracker_set_config): json holds keys as
        /// the creation takes them. Nothing changes on an error; a creation-only key throws
        /// with the key named.</summary>
        public void SetConfig(string json)
        {
            if (json == null) throw new ArgumentNullException(nameof(json));
            var bytes = Encoding.UTF8.GetBytes(json + "\0");
            Native.Check(Native.ct_tracker_set_config(Handle, bytes), "ct_tracker_set_config");
        }

        /// <summary>Describes the played plan and writes up to positions.Length points of its
        /// track into positions (which may be null to ask for PointCount only).</summary>
        public PlanInfo GetPlan(Double3[] positions)
        {
            var info = PlanInfo.Create();
            uint capacity = positions == null ? 0u : (uint)positions.Length;
            Native.Check(Native.ct_tracker_get_plan(Handle, ref info, positions, capacity), "ct_tracker_get_plan");
            return info;
        }

        /// <summary>The played plan and its whole polyline, for debug drawing every frame:
        /// writes the track's points into points and returns how many it wrote (0 without a
        /// plan). points is replaced by a larger array only when the plan has more points
        /// than it holds (pass null the first time); once it is large enough, no call
        /// allocates.</summary>
        public int GetPlanPolyline(ref Double3[] points, out PlanInfo info)
        {
            info = GetPlan(points);
            if (info.HasPlan == 0) return 0;
            if (points == null || info.PointCount > points.Length)
            {
                points = new Double3[info.PointCount];
                info = GetPlan(points);
            }
            return (int)Math.Min(info.PointCount, (uint)points.Length);
        }

        /// <summary>What the tracker keeps for debug drawing (ct_tracker_get_debug), its
        /// viewpoints, tracks and sight rays written into buffers (grown when too small).
        /// The returned struct's counts say how much of each array holds data; its pointer
        /// fields are only valid during the call.</summary>
        public DebugDraw GetDebug(DebugDrawBuffers buffers)
        {
            if (buffers == null) throw new ArgumentNullException("buffers");
            var d = DebugDraw.Create();
            Native.Check(Native.ct_tracker_get_debug(Handle, ref d), "ct_tracker_get_debug");
            if (buffers.Viewpoints.Length < d.ViewpointCount) buffers.Viewpoints = new Double3[d.ViewpointCount];
            uint points = d.TrackCount * d.PointsPerTrack;
            if (buffers.TrackPoints.Length < points) buffers.TrackPoints = new Double3[points];
            if (buffers.SightRayPoints.Length < 2 * d.SightRayCount) buffers.SightRayPoints = new Double3[2 * d.SightRayCount];
            if (buffers.SightRayClasses.Length < d.SightRayCount) buffers.SightRayClasses = new byte[d.SightRayCount];
            // Four handles rather than an array of them: nothing is allocated per call.
            GCHandle viewpoints = GCHandle.Alloc(buffers.Viewpoints, GCHandleType.Pinned);
            GCHandle tracks = GCHandle.Alloc(buffers.TrackPoints, GCHandleType.Pinned);
            GCHandle rays = GCHandle.Alloc(buffers.SightRayPoints, GCHandleType.Pinned);
            GCHandle classes = GCHandle.Alloc(buffers.SightRayClasses, GCHandleType.Pinned);
            try
            {
                d.ViewpointPositions = viewpoints.AddrOfPinnedObject();
                d.ViewpointCapacity = (uint)buffers.Viewpoints.Length;
                d.TrackPoints = tracks.AddrOfPinnedObject();
                d.TrackPointCapacity = (uint)buffers.TrackPoints.Length;
                d.SightRayPoints = rays.AddrOfPinnedObject();
                d.SightRayClasses = classes.AddrOfPinnedObject();
                d.SightRayCapacity = (uint)Math.Min(buffers.SightRayPoints.Length / 2, buffers.SightRayClasses.Length);
                Native.Check(Native.ct_tracker_get_debug(Handle, ref d), "ct_tracker_get_debug");
            }
            finally
            {
                viewpoints.Free();
                tracks.Free();
                rays.Free();
                classes.Free();
            }
            d.ViewpointPositions = d.TrackPoints = d.SightRayPoints = d.SightRayClasses = IntPtr.Zero;
            return d;
        }

        public void SetViewpoints(Viewpoint[] viewpoints)
        {
            if (viewpoints == null) throw new ArgumentNullException("viewpoints");
            Native.Check(Native.ct_tracker_set_viewpoints(Handle, viewpoints, (uint)viewpoints.Length),
                         "ct_tracker_set_viewpoints");
        }

        /// <summary>The host's own prediction: the target's base at now + i * stepS.</summary>
        public void SetPrediction(Double3[] positions, double stepS)
        {
            if (positions == null) throw new ArgumentNullException("positions");
            Native.Check(Native.ct_tracker_set_prediction(Handle, positions, (uint)positions.Length, stepS),
                         "ct_tracker_set_prediction");
        }

        public void SetPredictor(PredictorKind predictor)
        {
            Native.Check(Native.ct_tracker_set_predictor(Handle, predictor), "ct_tracker_set_predictor");
        }

        /// <summary>The player's look request (ct_tracker_set_look_input), applied from the next
        /// update: a stick's rates (rad/s, held until the next call) or a mouse's deltas (rad,
        /// added up until an update spends them).</summary>
        public void SetLookInput(LookMode mode, double yaw, double pitch, double zoom = 0)
        {
            var input = LookInput.Create();
            input.Mode = (int)mode;
            input.Yaw = yaw;
            input.Pitch = pitch;
            input.Zoom = zoom;
            Native.Check(Native.ct_tracker_set_look_input(Handle, ref input), "ct_tracker_set_look_input");
        }

        /// <summary>Destroys the tracker (waiting for its plan in flight, if any).</summary>
        public void Dispose()
        {
            disposed = true;
            handle.Dispose();
        }
    }
}
