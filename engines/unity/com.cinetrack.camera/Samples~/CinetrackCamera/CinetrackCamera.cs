// SPDX-License-Identifier: MIT
// A Unity example: a camera that cinetrack flies around a character. Put it on the Camera,
// drag the character's Transform into Target, choose the obstacle layers (colliders) and/or
// list MeshFilters, and press Play.
//
// The package's Runtime assembly (Cinetrack.cs, CinetrackUnity.cs) and its native plugin
// (Plugins/x86_64) are all it needs. Meshes fed to cinetrack, a MeshCollider's included,
// must be readable: Read/Write enabled in their import settings, or a player build keeps
// only the GPU copy (and the cooked physics copy) and has no vertices to read.
//
// This file needs UnityEngine; it is not compiled by the repository's tests. Everything it
// does with numbers goes through UnityConversion, which the tests do check, and its
// per-frame path allocates nothing (the same calls are measured by
// client.csharp.no_per_frame_allocation).
#if UNITY_5_3_OR_NEWER
using System;
using System.Collections.Generic;
using UnityEngine;

namespace Cinetrack
{
    [RequireComponent(typeof(Camera))]
    [DisallowMultipleComponent]
    public sealed class CinetrackCamera : MonoBehaviour
    {
        [Tooltip("The tracked character's root (its feet).")]
        public Transform target;

        [Tooltip("Optional: the character's CharacterController, the best source of its velocity.")]
        public CharacterController targetController;

        [Tooltip("Colliders on these layers are obstacles (triggers excluded). Colliders with a Rigidbody move: " +
                 "their transforms are sent every frame.")]
        public LayerMask obstacleLayers = 0;

        [Tooltip("Level geometry that never moves. Leave empty (and no obstacle layers) to collect every MeshFilter marked static.")]
        public MeshFilter[] staticGeometry = new MeshFilter[0];

        [Tooltip("Geometry that moves (doors, platforms): its transform is sent every frame.")]
        public MeshFilter[] dynamicGeometry = new MeshFilter[0];

        [Tooltip("Backend: Auto uses a ray-tracing GPU if there is one, else Embree on the CPU.")]
        public BackendKind backend = BackendKind.Auto;

        [Tooltip("JSON overriding the tracker's defaults (docs/CONFIG.md); empty for all defaults.")]
        [TextArea(2, 6)]
        public string configJson = "";

        [Tooltip("The character's walking speed, m/s, to turn the player's input into desired_velocity.")]
        public float walkSpeed = 1.5f;

        [Tooltip("Draw the played plan's track in the Scene view.")]
        public bool drawPlan = true;

        [Tooltip("Draw the tracker's debug data in the Scene view (ct_tracker_get_debug): the last plan's " +
                 "viewpoints and five cheapest tracks, the target sphere, the sight rays by class, the view guard.")]
        public bool drawDebug = false;

        /// <summary>The player's movement input (x right, y forward) in [-1, 1]. Set it from the
        /// new Input System; with the legacy Input Manager it is read from Horizontal/Vertical.</summary>
        [NonSerialized] public Vector2 moveInput;

        // A moving obstacle: its Transform, its cinetrack instance and the matrix buffer it
        // reuses every frame.
        sealed class Moving
        {
            public Transform transform;
            public Collider collider;  // null for a MeshFilter
            public uint instance;
            public readonly double[] matrix = new double[16];
        }

        Context context;
        Scene scene;
        Tracker tracker;
        readonly Dictionary<Mesh, uint> meshIds = new Dictionary<Mesh, uint>();
        readonly List<Moving> moving = new List<Moving>();
        readonly double[] matrix = new double[16];
        uint unitCube;
        Vector3 lastTargetPosition;
        float lastTargetYaw;
        bool hasLast;
        Double3[] plan;
        int planPoints;
        readonly DebugDrawBuffers debugBuffers = new DebugDrawBuffers();
        DebugDraw debug;

        void OnEnable()
        {
            if (target == null)
            {
                Debug.LogError("CinetrackCamera: no target", this);
                enabled = false;
                return;
            }
            try
            {
                context = new Context(backend, 0, (level, message) => {
                    if (level >= LogLevel.Warning) Debug.LogWarning(message, this); else Debug.Log(message, this);
                });
                scene = context.CreateScene();
                AddColliders();
                foreach (MeshFilter filter in StaticFilters())
                {
                    uint mesh = MeshId(filter.sharedMesh);
                    if (mesh == 0) continue;
                    UnityConversion.ToCinetrack(filter.transform.localToWorldMatrix, matrix);
                    scene.AddInstance(mesh, matrix);
                }
                foreach (MeshFilter filter in dynamicGeometry)
                {
                    if (filter == null || IsPartOfTarget(filter.transform)) continue;
                    uint mesh = MeshId(filter.sharedMesh);
                    if (mesh == 0) continue;
                    var m = new Moving { transform = filter.transform };
                    UnityConversion.ToCinetrack(filter.transform.localToWorldMatrix, m.matrix);
                    m.instance = scene.AddInstance(mesh, m.matrix, InstanceFlags.Dynamic);
                    moving.Add(m);
                }
                scene.Commit();
                tracker = scene.CreateTracker(string.IsNullOrEmpty(configJson) ? null : configJson);
                hasLast = false;
            }
            catch (Exception e)
            {
                Debug.LogException(e, this);
                Release();
                enabled = false;
            }
        }

        void OnDisable() { Release(); }

        void Release()
        {
            // Any order is safe (each handle keeps its parent alive); this one is the natural one.
            if (tracker != null) tracker.Dispose();
            if (scene != null) scene.Dispose();
            if (context != null) context.Dispose();
            tracker = null;
            scene = null;
            context = null;
            meshIds.Clear();
            moving.Clear();
            unitCube = 0;
        }

        // Every enabled, non-trigger collider on the obstacle layers, outside the target.
        void AddColliders()
        {
            if (obstacleLayers.value == 0) return;
            foreach (Collider collider in FindObjectsOfType<Collider>())
            {
                if (!collider.enabled || collider.isTrigger || IsPartOfTarget(collider.transform)) continue;
                if ((obstacleLayers.value & (1 << collider.gameObject.layer)) == 0) continue;
                bool dynamic = collider.attachedRigidbody != null;
                var m = dynamic ? new Moving { transform = collider.transform, collider = collider } : null;
                double[] transform16 = dynamic ? m.matrix : matrix;
                Mesh shape = UnityConversion.ColliderToCinetrack(collider, transform16);
                uint mesh = shape != null ? MeshId(shape) : UnitCubeId();
                if (mesh == 0) continue;
                uint instance = scene.AddInstance(mesh, transform16, dynamic ? InstanceFlags.Dynamic : InstanceFlags.None);
                if (dynamic)
                {
                    m.instance = instance;
                    moving.Add(m);
                }
            }
        }

        IEnumerable<MeshFilter> StaticFilters()
        {
            if (staticGeometry != null && staticGeometry.Length > 0)
            {
                foreach (MeshFilter filter in staticGeometry)
                    if (filter != null && !IsPartOfTarget(filter.transform)) yield return filter;
                yield break;
            }
            if (obstacleLayers.value != 0) yield break;  // the colliders describe the level
            foreach (MeshFilter filter in FindObjectsOfType<MeshFilter>())
                if (filter.gameObject.isStatic && !IsPartOfTarget(filter.transform)) yield return filter;
        }

        // The target's own geometry must not occlude the target (do not feed it, or flag it
        // NOT_OCCLUDER): everything under the target's Transform is left out.
        bool IsPartOfTarget(Transform t) { return t.IsChildOf(target); }

        uint UnitCubeId()
        {
            if (unitCube != 0) return unitCube;
            float[] xyz;
            uint[] indices;
            UnityConversion.UnitCube(out xyz, out indices);
            unitCube = scene.AddMesh(xyz, indices);
            return unitCube;
        }

        uint MeshId(Mesh mesh)
        {
            if (mesh == null) return 0;
            uint id;
            if (meshIds.TryGetValue(mesh, out id)) return id;
            if (!mesh.isReadable)
            {
                Debug.LogWarning("CinetrackCamera: mesh " + mesh.name + " is not readable (enable Read/Write in its import settings); skipped", this);
                return 0;
            }
            float[] xyz;
            uint[] indices;
            UnityConversion.MeshToCinetrack(mesh, out xyz, out indices); // mirrors z, reverses triangles
            if (indices.Length == 0) return 0;
            id = scene.AddMesh(xyz, indices);
            meshIds.Add(mesh, id);
            return id;
        }

        void LateUpdate()
        {
            if (tracker == null) return;
            float dt = Time.deltaTime;
            try
            {
                // Moving geometry first, so this frame's plans see it. A for loop over the
                // list and the per-obstacle matrix buffers: nothing here allocates.
                if (moving.Count > 0)
                {
                    for (int i = 0; i < moving.Count; ++i)
                    {
                        Moving m = moving[i];
                        if (m.transform == null || !m.transform.hasChanged) continue;
                        if (m.collider != null)
                            UnityConversion.ColliderToCinetrack(m.collider, m.matrix);
                        else
                            UnityConversion.ToCinetrack(m.transform.localToWorldMatrix, m.matrix);
                        scene.SetTransform(m.instance, m.matrix);
                        m.transform.hasChanged = false;
                    }
                    scene.Commit();
                }

                CameraPose pose = tracker.Update(dt, CurrentTarget(dt));
                UnityConversion.ApplyPose(pose, transform);
                if (drawPlan)
                {
                    PlanInfo info;
                    planPoints = tracker.GetPlanPolyline(ref plan, out info);
                }
                if (drawDebug) debug = tracker.GetDebug(debugBuffers);
            }
            catch (CinetrackException e)
            {
                // e.NativeMessage names the argument that was refused.
                Debug.LogException(e, this);
                enabled = false;
            }
        }

        TargetState CurrentTarget(float dt)
        {
            Vector3 position = target.position;
            float yaw = target.eulerAngles.y;
            Vector3 velocity = Vector3.zero;
            float yawRate = 0; // Unity radians per second, positive turning right
            if (targetController != null)
                velocity = targetController.velocity;
            else if (hasLast && dt > 0)
                velocity = (position - lastTargetPosition) / dt;
            if (hasLast && dt > 0) yawRate = Mathf.DeltaAngle(lastTargetYaw, yaw) * Mathf.Deg2Rad / dt;
            lastTargetPosition = position;
            lastTargetYaw = yaw;
            hasLast = true;

#if ENABLE_LEGACY_INPUT_MANAGER
            moveInput = new Vector2(Input.GetAxis("Horizontal"), Input.GetAxis("Vertical"));
#endif
            // The player's input, relative to where the camera looks, flattened to the ground.
            Vector3 forward = Vector3.ProjectOnPlane(transform.forward, Vector3.up).normalized;
            Vector3 right = Vector3.Cross(Vector3.up, forward);
            Vector3 desired = Vector3.ClampMagnitude(forward * moveInput.y + right * moveInput.x, 1f) * walkSpeed;

            return UnityConversion.TargetToCinetrack(position, velocity, desired, yawRate);
        }

        void OnDrawGizmos()
        {
            if (drawDebug) DrawDebugGizmos();
            if (!drawPlan || plan == null || planPoints < 2) return;
            Gizmos.color = Color.cyan;
            for (int i = 1; i < planPoints; ++i)
                Gizmos.DrawLine(UnityConversion.ToUnityVector(plan[i - 1]), UnityConversion.ToUnityVector(plan[i]));
        }

        // The colours of docs/INTEGRATION.md#debug-drawing.
        void DrawDebugGizmos()
        {
            int per = (int)debug.PointsPerTrack;
            for (int t = (int)debug.TrackCount - 1; t >= 0; --t)
            {
                Gizmos.color = t == 0 ? Color.green : Color.blue;
                for (int k = 1; k < per; ++k)
                    Gizmos.DrawLine(UnityConversion.ToUnityVector(debugBuffers.TrackPoints[t * per + k - 1]),
                                    UnityConversion.ToUnityVector(debugBuffers.TrackPoints[t * per + k]));
            }
            for (int v = 0; v < (int)debug.ViewpointCount; ++v)
            {
                Gizmos.color = v == debug.GoalViewpoint ? Color.yellow : Color.white;
                Gizmos.DrawWireCube(UnityConversion.ToUnityVector(debugBuffers.Viewpoints[v]), Vector3.one * 0.2f);
            }
            Gizmos.color = Color.cyan;
            Gizmos.DrawWireSphere(UnityConversion.ToUnityVector(debug.TargetCentre), (float)debug.TargetRadius);
            for (int r = 0; r < (int)debug.SightRayCount; ++r)
            {
                byte c = debugBuffers.SightRayClasses[r];
                Gizmos.color = c == (byte)RayClass.Visible ? Color.green
                             : c == (byte)RayClass.Occluded ? new Color(1f, 0.55f, 0f) : Color.red;
                Gizmos.DrawLine(UnityConversion.ToUnityVector(debugBuffers.SightRayPoints[2 * r]),
                                UnityConversion.ToUnityVector(debugBuffers.SightRayPoints[2 * r + 1]));
            }
            if (debug.ViewGuardActive != 0)
            {
                Gizmos.color = Color.magenta;
                Gizmos.DrawLine(transform.position, transform.position - UnityConversion.ToUnityVector(debug.ViewGuardOffset));
            }
        }
    }
}
#endif
