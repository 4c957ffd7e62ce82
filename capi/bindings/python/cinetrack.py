# SPDX-License-Identifier: MIT
"""cinetrack for Python: a ctypes binding of the C ABI (capi/include/cinetrack/cinetrack.h).

Standard library only. Two layers:

* The raw ABI: every ``ct_*`` function is declared on :data:`lib` with its argtypes and
  restype, and the structs are mirrored field for field (:class:`TargetState`,
  :class:`CameraPose`, :class:`TrackerStats`, :class:`PlanInfo`, :class:`ContextDesc`),
  each filling its own ``struct_size``. A call that returns an error status raises
  :class:`CinetrackError` carrying the status name and ``ct_last_error_message()``.
* A small Pythonic layer: :class:`Context`, :class:`Scene` and :class:`Tracker`, each a
  context manager that destroys its handle on exit (or on :meth:`close`).

The library is found, in this order, at ``$CINETRACK_LIBRARY`` (a file path), next to this
module, in the repository's ``build*/capi/`` folders, and last through the system loader
(``LD_LIBRARY_PATH``, ``PATH`` on Windows). Conventions are the library's: right-handed,
+Y up, metres, seconds, 4x4 matrices column-major (16 numbers); see docs/DESIGN.md#coordinates.

Thread rules are the library's too: one handle is used by one thread at a time.
"""

import ctypes
import enum
import glob
import json
import numbers
import os
import sys

__all__ = [
    "CinetrackError", "LibraryNotFoundError", "VersionMismatchError", "Status", "BackendKind",
    "LogLevel", "RayClass", "PredictorKind", "TargetState", "CameraPose", "TrackerStats",
    "PlanInfo", "ContextDesc", "Context", "Scene", "Tracker", "lib", "load_library", "version",
    "library_path", "INSTANCE_DYNAMIC", "INSTANCE_NOT_OCCLUDER", "IDENTITY",
]

# ---- Constants mirrored from the header ---------------------------------------------------

VERSION_MAJOR = 0
VERSION_MINOR = 2
VERSION_PATCH = 0


def make_version(major, minor, patch):
    """CT_MAKE_VERSION: the packed form ct_version() returns."""
    return (major << 22) | (minor << 12) | patch


VERSION = make_version(VERSION_MAJOR, VERSION_MINOR, VERSION_PATCH)

INSTANCE_DYNAMIC = 0x1
INSTANCE_NOT_OCCLUDER = 0x2

MAX_MESH_VERTICES = 1 << 26
MAX_MESH_TRIANGLES = 1 << 26
MAX_RAYS_PER_CALL = 1 << 26
MAX_COORDINATE = 1e7
MAX_DISTANCE = 1e3
MAX_TIME_STEP = 60.0
MAX_YAW_RATE = 100.0
MIN_AXIS_SCALE = 1e-6
MAX_WORKER_THREADS = 1024
MAX_VIEWPOINTS = 64
MAX_PREDICTION_POINTS = 1 << 20
MAX_LOOK_INPUT = 100.0

IDENTITY = (1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0)


class Status(enum.IntEnum):
    OK = 0
    ERROR_INVALID_ARGUMENT = -1
    ERROR_NOT_FOUND = -2
    ERROR_OUT_OF_MEMORY = -3
    ERROR_BACKEND_UNAVAILABLE = -4
    ERROR_DEVICE_LOST = -5
    ERROR_INVALID_STATE = -6
    ERROR_INTERNAL = -7


class BackendKind(enum.IntEnum):
    AUTO = 0
    EMBREE = 1
    VULKAN_RT = 2


class LogLevel(enum.IntEnum):
    DEBUG = 0
    INFO = 1
    WARNING = 2
    ERROR = 3


class RayClass(enum.IntEnum):
    VISIBLE = 0
    OCCLUDED = 1
    COLLIDED = 2


class PredictorKind(enum.IntEnum):
    BULLET = 0
    HOST = 1
    CONSTANT_VELOCITY = 2


class CutReason(enum.IntEnum):
    """ct_cut_reason: why a frame starts a new shot (CameraPose.cut_reason)."""
    NONE = 0
    EDITOR = 1
    TELEPORT = 2
    LONG_FRAME = 3
    LOST_CAMERA = 4


class LookMode(enum.IntEnum):
    RATE = 0
    DELTA = 1


class LookState(enum.IntEnum):
    OFF = 0
    STEERING = 1
    RECENTERING = 2


# ---- Errors -------------------------------------------------------------------------------


class CinetrackError(Exception):
    """An error status from the library.

    Attributes: ``status`` (a :class:`Status`, or the raw int for a status this binding does
    not know), ``status_name`` ("CT_ERROR_INVALID_ARGUMENT"), ``message`` (the library's
    ct_last_error_message(), naming the argument) and ``function`` (the ct_* call)."""

    def __init__(self, status, status_name, message, function=None):
        self.status = status
        self.status_name = status_name
        self.message = message
        self.function = function
        where = function + ": " if function else ""
        super().__init__("%s%s: %s" % (where, status_name, message))


class LibraryNotFoundError(OSError):
    """The shared library could not be found or loaded; the message lists where it looked."""


class VersionMismatchError(ImportError):
    """The shared library's version does not fit the header this binding mirrors."""


# ---- Structs, field for field as in cinetrack.h ---------------------------------------------

_c_double3 = ctypes.c_double * 3
_c_double4 = ctypes.c_double * 4
DEBUG_BEST_TRACKS = 5  # CT_DEBUG_BEST_TRACKS

# Opaque handle types, so that a scene handle passed where a context is expected is refused
# by ctypes instead of reaching the library.
class _ContextT(ctypes.Structure):
    pass


class _SceneT(ctypes.Structure):
    pass


class _TrackerT(ctypes.Structure):
    pass


ContextHandle = ctypes.POINTER(_ContextT)
SceneHandle = ctypes.POINTER(_SceneT)
TrackerHandle = ctypes.POINTER(_TrackerT)


class _SizedStructure(ctypes.Structure):
    """A struct whose first field is struct_size, filled with sizeof(the struct)."""

    def __init__(self, **fields):
        super().__init__()
        self.struct_size = ctypes.sizeof(type(self))
        for name, value in fields.items():
            if name not in self._field_names():
                raise TypeError("%s has no field %r" % (type(self).__name__, name))
            setattr(self, name, value)

    @classmethod
    def _field_names(cls):
        return [f[0] for f in cls._fields_]

    def as_dict(self):
        out = {}
        for name, ctype in self._fields_:
            value = getattr(self, name)
            if isinstance(value, ctypes.Array):
                value = tuple(value)
            out[name] = value
        return out

    def __repr__(self):
        parts = []
        for name, value in self.as_dict().items():
            if name in ("struct_size", "reserved"):
                continue
            if isinstance(value, tuple):
                value = "(" + ", ".join("%.6g" % v for v in value) + ")"
            elif isinstance(value, float):
                value = "%.6g" % value
            parts.append("%s=%s" % (name, value))
        return "%s(%s)" % (type(self).__name__, ", ".join(parts))


class TargetState(_SizedStructure):
    """ct_target_state: the tracked target this frame (metres, m/s, rad/s)."""
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("behavior", ctypes.c_int32),
        ("position", _c_double3),
        ("velocity", _c_double3),
        ("desired_velocity", _c_double3),
        ("yaw_rate", ctypes.c_double),
    ]


class CameraPose(_SizedStructure):
    """ct_camera_pose: orientation is a unit quaternion (x, y, z, w) looking along local -Z."""
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
        ("position", _c_double3),
        ("orientation", _c_double4),
        ("look_at", _c_double3),
        ("visibility", ctypes.c_double),
        ("cut", ctypes.c_uint32),  # 1: this frame starts a new shot (the tracker cut on its own)
        ("cut_reason", ctypes.c_int32),  # a CutReason
    ]


class TrackerStats(_SizedStructure):
    """ct_tracker_stats: counters and the last plan's figures."""
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("backend", ctypes.c_int32),
        ("plans", ctypes.c_uint64),
        ("dropped_plans", ctypes.c_uint64),
        ("failed_plans", ctypes.c_uint64),
        ("last_plan_rays", ctypes.c_uint64),
        ("last_plan_ms", ctypes.c_double),
        ("expected_latency_ms", ctypes.c_double),
        ("time", ctypes.c_double),
        ("best_cost", ctypes.c_double),
        ("cost_occlusion", ctypes.c_double),
        ("cost_collision", ctypes.c_double),
        ("cost_distance_range", ctypes.c_double),
        ("cost_view_angle", ctypes.c_double),
        ("cost_distance_change", ctypes.c_double),
        ("cost_transition", ctypes.c_double),
        ("mean_cost_of_five_best", ctypes.c_double),
        ("scales", _c_double4),
        ("fail_ratio", _c_double4),
        ("goal_viewpoint", ctypes.c_int32),
        ("predictor", ctypes.c_int32),
        ("plan_in_flight", ctypes.c_uint32),
        ("predictor_fallback", ctypes.c_uint32),
        ("teleport_cuts", ctypes.c_uint64),
        ("long_frame_cuts", ctypes.c_uint64),
        ("lost_camera_cuts", ctypes.c_uint64),
        ("async_waits", ctypes.c_uint64),
        ("editor_cuts", ctypes.c_uint64),
        ("view_guard_moves", ctypes.c_uint64),
        ("view_guard_jumps", ctypes.c_uint64),
        ("view_guard_state", ctypes.c_uint32),
        ("reserved_guard", ctypes.c_uint32),
        ("look_state", ctypes.c_uint32),
        ("look_blocked", ctypes.c_uint32),
        ("look_offset_deg", ctypes.c_double),
    ]


class LookInput(_SizedStructure):
    """ct_look_input: the player's look request (rad/s or rad; zoom as a natural log)."""
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("mode", ctypes.c_int32),
        ("yaw", ctypes.c_double),
        ("pitch", ctypes.c_double),
        ("zoom", ctypes.c_double),
    ]


class PlanInfo(_SizedStructure):
    """ct_plan_info: the played plan, for debug drawing."""
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("has_plan", ctypes.c_uint32),
        ("start_time", ctypes.c_double),
        ("horizon", ctypes.c_double),
        ("goal", _c_double3),
        ("track_index", ctypes.c_uint32),
        ("goal_viewpoint", ctypes.c_int32),
        ("point_count", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
        ("cost", ctypes.c_double),
    ]


class DebugDraw(_SizedStructure):
    """ct_debug_draw: what the tracker keeps for debug drawing; the buffers are the
    caller's (Tracker.debug fills them)."""
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("has_plan", ctypes.c_uint32),
        ("viewpoint_positions", ctypes.POINTER(ctypes.c_double)),
        ("track_points", ctypes.POINTER(ctypes.c_double)),
        ("sight_ray_points", ctypes.POINTER(ctypes.c_double)),
        ("sight_ray_classes", ctypes.POINTER(ctypes.c_uint8)),
        ("viewpoint_capacity", ctypes.c_uint32),
        ("track_point_capacity", ctypes.c_uint32),
        ("sight_ray_capacity", ctypes.c_uint32),
        ("viewpoint_count", ctypes.c_uint32),
        ("goal_viewpoint", ctypes.c_int32),
        ("track_count", ctypes.c_uint32),
        ("points_per_track", ctypes.c_uint32),
        ("sight_ray_count", ctypes.c_uint32),
        ("track_costs", ctypes.c_double * DEBUG_BEST_TRACKS),
        ("goal_position", _c_double3),
        ("target_centre", _c_double3),
        ("target_radius", ctypes.c_double),
        ("distance_min", ctypes.c_double),
        ("distance_max", ctypes.c_double),
        ("view_guard_offset", _c_double3),
        ("view_guard_active", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
    ]


# void (*ct_log_callback)(void* user_data, ct_log_level level, const char* message)
LogCallback = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int32, ctypes.c_char_p)


class ContextDesc(_SizedStructure):
    """ct_context_desc. log_callback must be a LogCallback kept alive by the caller."""
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("backend", ctypes.c_int32),
        ("worker_threads", ctypes.c_uint32),
        ("log_callback", LogCallback),
        ("log_user_data", ctypes.c_void_p),
        ("scene_memory_limit_bytes", ctypes.c_uint64),
        ("job_system", ctypes.c_void_p),
    ]


# void (*ct_task_fn)(void* task_data, uint32_t task_index)
TaskFn = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_uint32)
# void (*ct_job_fn)(void* job_data)
JobFn = ctypes.CFUNCTYPE(None, ctypes.c_void_p)
# void (*ct_run_tasks_fn)(void* user_data, ct_task_fn task, void* task_data, uint32_t count)
RunTasksFn = ctypes.CFUNCTYPE(None, ctypes.c_void_p, TaskFn, ctypes.c_void_p, ctypes.c_uint32)
# void (*ct_start_job_fn)(void* user_data, ct_job_fn job, void* job_data)
StartJobFn = ctypes.CFUNCTYPE(None, ctypes.c_void_p, JobFn, ctypes.c_void_p)


class JobSystem(_SizedStructure):
    """ct_job_system. run_tasks and start_job must be kept alive by the caller as long as
    the context and everything made from it."""
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("concurrency", ctypes.c_uint32),
        ("run_tasks", RunTasksFn),
        ("start_job", StartJobFn),
        ("user_data", ctypes.c_void_p),
    ]


STRUCTS = {
    "ct_target_state": TargetState,
    "ct_camera_pose": CameraPose,
    "ct_tracker_stats": TrackerStats,
    "ct_look_input": LookInput,
    "ct_plan_info": PlanInfo,
    "ct_debug_draw": DebugDraw,
    "ct_context_desc": ContextDesc,
    "ct_job_system": JobSystem,
}

# ---- Prototypes -----------------------------------------------------------------------------

_STATUS = "status"  # marks a function returning ct_status (checked, raises on error)
_P = ctypes.POINTER

PROTOTYPES = [
    # name, restype, argtypes
    ("ct_version", ctypes.c_uint32, []),
    ("ct_last_error_message", ctypes.c_char_p, []),
    ("ct_status_name", ctypes.c_char_p, [ctypes.c_int32]),
    ("ct_context_create", _STATUS, [_P(ContextDesc), _P(ContextHandle)]),
    ("ct_context_backend", _STATUS, [ContextHandle, _P(ctypes.c_int32)]),
    ("ct_context_destroy", None, [ContextHandle]),
    ("ct_scene_create", _STATUS, [ContextHandle, _P(SceneHandle)]),
    ("ct_scene_add_mesh", _STATUS, [SceneHandle, _P(ctypes.c_float), ctypes.c_uint32,
                                    _P(ctypes.c_uint32), ctypes.c_uint32, _P(ctypes.c_uint32)]),
    ("ct_scene_remove_mesh", _STATUS, [SceneHandle, ctypes.c_uint32]),
    ("ct_scene_add_instance", _STATUS, [SceneHandle, ctypes.c_uint32, _P(ctypes.c_double),
                                        ctypes.c_uint32, _P(ctypes.c_uint32)]),
    ("ct_scene_set_transform", _STATUS, [SceneHandle, ctypes.c_uint32, _P(ctypes.c_double)]),
    ("ct_scene_set_instance_velocity", _STATUS,
     [SceneHandle, ctypes.c_uint32, _P(ctypes.c_double), _P(ctypes.c_double)]),
    ("ct_scene_remove_instance", _STATUS, [SceneHandle, ctypes.c_uint32]),
    ("ct_scene_commit", _STATUS, [SceneHandle]),
    ("ct_scene_classify_rays", _STATUS, [SceneHandle, _P(ctypes.c_float), _P(ctypes.c_float),
                                         ctypes.c_uint32, _P(ctypes.c_uint8)]),
    ("ct_scene_destroy", None, [SceneHandle]),
    ("ct_tracker_create", _STATUS, [SceneHandle, ctypes.c_char_p, _P(TrackerHandle)]),
    ("ct_tracker_set_viewpoints", _STATUS, [TrackerHandle, _P(ctypes.c_double), ctypes.c_uint32]),
    ("ct_tracker_reset", _STATUS, [TrackerHandle, _P(TargetState), _P(ctypes.c_double)]),
    ("ct_tracker_update", _STATUS, [TrackerHandle, ctypes.c_double, _P(TargetState), _P(CameraPose)]),
    ("ct_tracker_set_prediction", _STATUS, [TrackerHandle, _P(ctypes.c_double), ctypes.c_uint32,
                                            ctypes.c_double]),
    ("ct_tracker_set_predictor", _STATUS, [TrackerHandle, ctypes.c_int32]),
    ("ct_tracker_set_look_input", _STATUS, [TrackerHandle, ctypes.POINTER(LookInput)]),
    ("ct_tracker_get_stats", _STATUS, [TrackerHandle, _P(TrackerStats)]),
    ("ct_tracker_get_plan", _STATUS, [TrackerHandle, _P(PlanInfo), _P(ctypes.c_double), ctypes.c_uint32]),
    ("ct_tracker_get_debug", _STATUS, [TrackerHandle, _P(DebugDraw)]),
    ("ct_tracker_get_config", _STATUS, [TrackerHandle, ctypes.c_char_p, ctypes.c_size_t,
                                        _P(ctypes.c_size_t)]),
    ("ct_tracker_set_config", _STATUS, [TrackerHandle, ctypes.c_char_p]),
    ("ct_tracker_destroy", None, [TrackerHandle]),
]

# ---- Loading ----------------------------------------------------------------------------------

if sys.platform.startswith("win"):
    _LIBRARY_NAMES = ["cinetrack.dll", "libcinetrack.dll"]
elif sys.platform == "darwin":
    _LIBRARY_NAMES = ["libcinetrack.dylib"]
else:
    _LIBRARY_NAMES = ["libcinetrack.so", "libcinetrack.so.0"]


def _candidate_paths():
    here = os.path.dirname(os.path.abspath(__file__))
    paths = [os.path.join(here, name) for name in _LIBRARY_NAMES]
    # This module lives at <repo>/capi/bindings/python/: look in the repository's build trees.
    root = os.path.normpath(os.path.join(here, os.pardir, os.pardir, os.pardir))
    for build in sorted(glob.glob(os.path.join(root, "build*"))):
        for name in _LIBRARY_NAMES:
            paths.append(os.path.join(build, "capi", name))
    return paths


def _check_status(result, func, args):
    if result == 0:
        return result
    # Read the message right away, on this thread, before any other cinetrack call.
    message = _lib.ct_last_error_message().decode("utf-8", "replace")
    name = _lib.ct_status_name(result).decode("ascii", "replace")
    try:
        status = Status(result)
    except ValueError:
        status = result
    raise CinetrackError(status, name, message, func.__name__)


def _declare(cdll):
    for name, restype, argtypes in PROTOTYPES:
        try:
            func = getattr(cdll, name)
        except AttributeError:
            raise LibraryNotFoundError("%s does not export %s: a library older than this binding?"
                                       % (cdll._name, name))
        func.argtypes = argtypes
        if restype is _STATUS:
            func.restype = ctypes.c_int32
            func.errcheck = _check_status
        else:
            func.restype = restype


_lib = None
_library_path = None


def load_library(path=None):
    """Loads (once) and returns the shared library with every prototype declared.

    path overrides the search; otherwise $CINETRACK_LIBRARY, next to this module, the
    repository's build*/capi/ folders, then the system loader. Raises LibraryNotFoundError
    listing every place tried, or VersionMismatchError."""
    global _lib, _library_path
    if _lib is not None and path is None:
        return _lib
    tried = []
    candidates = []
    if path:
        candidates.append(path)
    else:
        env = os.environ.get("CINETRACK_LIBRARY")
        if env:
            candidates.append(env)
            if not os.path.exists(env):
                raise LibraryNotFoundError("CINETRACK_LIBRARY=%s: no such file" % env)
        else:
            candidates.extend(p for p in _candidate_paths() if os.path.exists(p))
            candidates.extend(_LIBRARY_NAMES)  # the system loader's search path
            tried.extend(p for p in _candidate_paths() if not os.path.exists(p))
    cdll = None
    for candidate in candidates:
        try:
            cdll = ctypes.CDLL(candidate)
            _library_path = candidate
            break
        except OSError as e:
            tried.append("%s (%s)" % (candidate, e))
    if cdll is None:
        raise LibraryNotFoundError(
            "cannot load the cinetrack shared library. Set CINETRACK_LIBRARY to its path "
            "(e.g. build/capi/libcinetrack.so). Tried:\n  " + "\n  ".join(tried))
    _lib_candidate = cdll
    _declare(_lib_candidate)
    _check_version(_lib_candidate.ct_version())
    _lib = _lib_candidate
    return _lib


def _check_version(packed):
    major, minor, patch = packed >> 22, (packed >> 12) & 0x3FF, packed & 0xFFF
    # Same major; the library may be newer (fields are only appended), not older. While the
    # major is 0 every minor may break, so it must match too.
    if major != VERSION_MAJOR or minor < VERSION_MINOR or (major == 0 and minor != VERSION_MINOR):
        raise VersionMismatchError(
            "the cinetrack library is version %d.%d.%d but this binding mirrors the header of "
            "%d.%d.%d" % (major, minor, patch, VERSION_MAJOR, VERSION_MINOR, VERSION_PATCH))


def library_path():
    """The path the library was loaded from (None before loading)."""
    return _library_path


def version():
    """The library's version as (major, minor, patch)."""
    packed = load_library().ct_version()
    return packed >> 22, (packed >> 12) & 0x3FF, packed & 0xFFF


class _LazyLibrary:
    """`cinetrack.lib.ct_scene_commit(...)`: the raw ABI, loaded on first use."""

    def __getattr__(self, name):
        return getattr(load_library(), name)


lib = _LazyLibrary()

# ---- Array helpers ------------------------------------------------------------------------------


def _flatten(values, what):
    """A flat list of numbers from a flat sequence, a sequence of tuples, or a buffer."""
    if isinstance(values, (bytes, str)):
        raise TypeError("%s: expected numbers, got %s" % (what, type(values).__name__))
    flat = []
    for v in values:
        if isinstance(v, numbers.Real):
            flat.append(v)
        else:
            flat.extend(v)
    return flat


def _from_buffer(ctype, values):
    """A copy of a contiguous buffer (array.array, numpy array, ...) whose items are exactly
    ctype, or None when values is not such a buffer."""
    if isinstance(values, (bytes, bytearray, str, list, tuple)):
        return None
    try:
        view = memoryview(values)
    except TypeError:
        return None
    with view:
        if not view.contiguous or view.itemsize != ctypes.sizeof(ctype):
            return None
        kind = view.format.lstrip("@=<")
        floats = ctype in (ctypes.c_float, ctypes.c_double)
        # Same size and kind (a signed 32-bit index buffer is taken as is: a negative index
        # reads as a huge one, which the library refuses).
        if (floats and kind not in ("f", "d")) or (not floats and kind not in ("I", "L", "i", "l")):
            return None
        count = view.nbytes // view.itemsize
        return (ctype * count).from_buffer_copy(view.cast("B"))


def _array(ctype, values, what, multiple=1):
    """(ctype array, element count) holding values; the count is checked to be a multiple."""
    if isinstance(values, ctypes.Array) and values._type_ is ctype:
        arr = values
    else:
        arr = _from_buffer(ctype, values)
        if arr is None:
            flat = _flatten(values, what)
            try:
                arr = (ctype * len(flat))(*flat)
            except TypeError as e:
                raise TypeError("%s: %s" % (what, e))
    if len(arr) % multiple:
        raise ValueError("%s: %d numbers is not a multiple of %d" % (what, len(arr), multiple))
    return arr, len(arr) // multiple


def _matrix(transform, what="transform"):
    if transform is None:
        transform = IDENTITY
    arr, n = _array(ctypes.c_double, transform, what)
    if n != 16:
        raise ValueError("%s: expected 16 numbers (a column-major 4x4), got %d" % (what, n))
    return arr


def _enum_value(enum_type, value, what):
    if isinstance(value, str):
        try:
            return enum_type[value.upper()]
        except KeyError:
            raise ValueError("%s: unknown %s %r (one of %s)" % (
                what, enum_type.__name__, value, ", ".join(m.name.lower() for m in enum_type)))
    return enum_type(value)


def _target(target):
    if isinstance(target, TargetState):
        return target
    if isinstance(target, dict):
        return TargetState(**target)
    raise TypeError("target: expected a TargetState or a dict of its fields, got %s"
                    % type(target).__name__)


# ---- The Pythonic layer ------------------------------------------------------------------------


class _Handle:
    """Owns one library handle; close() (or leaving a with block) destroys it once."""

    _destroy_name = None

    def __init__(self):
        self._handle = None

    @property
    def handle(self):
        if not self._handle:
            raise ValueError("%s is closed" % type(self).__name__)
        return self._handle

    @property
    def closed(self):
        return not self._handle

    def close(self):
        if self._handle:
            handle, self._handle = self._handle, None
            getattr(_lib, self._destroy_name)(handle)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __del__(self):
        try:
            self.close()
        except Exception:  # interpreter shutdown: the library may already be gone
            pass


class Context(_Handle):
    """A context: the backend and worker threads shared by its scenes and trackers.

    backend: a BackendKind or its name ("auto", "embree", "vulkan_rt").
    worker_threads: 0 = all cores.
    log: a callable(level: LogLevel, message: str), called on the calling thread inside
         the call that produced the message; may be None."""

    _destroy_name = "ct_context_destroy"

    def __init__(self, backend=BackendKind.AUTO, worker_threads=0, log=None):
        super().__init__()
        load_library()
        self._log = log
        self._callback = LogCallback(self._on_log) if log else LogCallback()
        desc = ContextDesc(backend=_enum_value(BackendKind, backend, "backend"),
                           worker_threads=worker_threads, log_callback=self._callback)
        handle = ContextHandle()
        _lib.ct_context_create(ctypes.byref(desc), ctypes.byref(handle))
        self._handle = handle

    def _on_log(self, user_data, level, message):
        try:
            level = LogLevel(level)
        except ValueError:
            pass
        try:
            self._log(level, message.decode("utf-8", "replace") if message else "")
        except Exception as e:  # never let a Python exception unwind through C
            sys.stderr.write("cinetrack: log callback raised %r\n" % (e,))

    @property
    def backend(self):
        """The backend the context runs on (never AUTO)."""
        kind = ctypes.c_int32()
        _lib.ct_context_backend(self.handle, ctypes.byref(kind))
        try:
            return BackendKind(kind.value)
        except ValueError:
            return kind.value

    def create_scene(self):
        return Scene(self)

    # The ctypes callback object stays referenced by this Python object, which every Scene
    # made from it references: the library may log through it until its last scene is gone.


class Scene(_Handle):
    """A scene: meshes (geometry only) placed in the world by instances."""

    _destroy_name = "ct_scene_destroy"

    def __init__(self, context):
        super().__init__()
        self._context = context  # keeps the context (and its log callback) alive
        handle = SceneHandle()
        _lib.ct_scene_create(context.handle, ctypes.byref(handle))
        self._handle = handle

    @property
    def context(self):
        return self._context

    def add_mesh(self, vertices, indices):
        """Adds a mesh and returns its id.

        vertices: xyz floats (metres), flat or as triples. indices: three per triangle,
        counter-clockwise seen from outside, flat or as triples."""
        xyz, vertex_count = _array(ctypes.c_float, vertices, "vertices", 3)
        idx, triangle_count = _array(ctypes.c_uint32, indices, "indices", 3)
        mesh_id = ctypes.c_uint32()
        _lib.ct_scene_add_mesh(self.handle, xyz, vertex_count, idx, triangle_count, ctypes.byref(mesh_id))
        return mesh_id.value

    def remove_mesh(self, mesh_id):
        _lib.ct_scene_remove_mesh(self.handle, mesh_id)

    def add_instance(self, mesh_id, transform=None, dynamic=False, not_occluder=False, flags=0):
        """Places a mesh; transform is a column-major 4x4 (16 numbers), None = identity.
        Returns the instance id."""
        flags = int(flags) | (INSTANCE_DYNAMIC if dynamic else 0) | (INSTANCE_NOT_OCCLUDER if not_occluder else 0)
        instance_id = ctypes.c_uint32()
        _lib.ct_scene_add_instance(self.handle, mesh_id, _matrix(transform), flags, ctypes.byref(instance_id))
        return instance_id.value

    def set_transform(self, instance_id, transform):
        _lib.ct_scene_set_transform(self.handle, instance_id, _matrix(transform))

    def set_instance_velocity(self, instance_id, linear, angular=None):
        """A DYNAMIC instance's velocity (m/s, and rad/s about its origin; None = none),
        which the following commits carry it on at for motion prediction."""
        lin, n = _array(ctypes.c_double, linear, "linear_velocity3")
        if n != 3:
            raise ValueError("linear_velocity3: expected 3 numbers, got %d" % n)
        ang = None
        if angular is not None:
            ang, n = _array(ctypes.c_double, angular, "angular_velocity3")
            if n != 3:
                raise ValueError("angular_velocity3: expected 3 numbers, got %d" % n)
        _lib.ct_scene_set_instance_velocity(self.handle, instance_id, lin, ang)

    def remove_instance(self, instance_id):
        _lib.ct_scene_remove_instance(self.handle, instance_id)

    def commit(self):
        _lib.ct_scene_commit(self.handle)

    def classify_rays(self, origins, targets, as_bytes=False):
        """Classifies rays origins[i] -> targets[i] (xyz, flat or triples, or float32
        buffers) against the last commit; returns a list of RayClass, or with as_bytes the
        raw bytes (one ct_ray_class per ray), faster for many rays."""
        o, n = _array(ctypes.c_float, origins, "origins", 3)
        t, m = _array(ctypes.c_float, targets, "targets", 3)
        if n != m:
            raise ValueError("origins and targets differ in length: %d and %d rays" % (n, m))
        classes = (ctypes.c_uint8 * max(n, 1))()
        _lib.ct_scene_classify_rays(self.handle, o, t, n, classes)
        if as_bytes:
            return bytes(classes)[:n]
        return [RayClass(c) for c in classes[:n]]

    def tracker(self, config=None):
        return Tracker(self, config)


class Tracker(_Handle):
    """Plans camera tracks through a scene. config: a dict (turned into JSON), a JSON string,
    or None for all defaults (see docs/CONFIG.md)."""

    _destroy_name = "ct_tracker_destroy"

    def __init__(self, scene, config=None):
        super().__init__()
        self._scene = scene
        if isinstance(config, dict):
            config = json.dumps(config)
        handle = TrackerHandle()
        _lib.ct_tracker_create(scene.handle, config.encode("utf-8") if config is not None else None,
                               ctypes.byref(handle))
        self._handle = handle
        self._pose = CameraPose()

    @property
    def scene(self):
        return self._scene

    def update(self, dt, target, out=None):
        """Advances the clock by dt seconds and returns the CameraPose for the new time.
        target: a TargetState or a dict of its fields. out: a CameraPose to fill (default:
        a new one each call)."""
        pose = out if out is not None else CameraPose()
        _lib.ct_tracker_update(self.handle, dt, ctypes.byref(_target(target)), ctypes.byref(pose))
        return pose

    def reset(self, target, camera_position=None):
        camera = None
        if camera_position is not None:
            camera, n = _array(ctypes.c_double, camera_position, "camera_position")
            if n != 3:
                raise ValueError("camera_position: expected 3 numbers, got %d" % n)
        _lib.ct_tracker_reset(self.handle, ctypes.byref(_target(target)), camera)

    def stats(self):
        stats = TrackerStats()
        _lib.ct_tracker_get_stats(self.handle, ctypes.byref(stats))
        return stats

    def plan(self):
        """(PlanInfo, [(x, y, z), ...]): the played plan and its track polyline."""
        info = PlanInfo()
        _lib.ct_tracker_get_plan(self.handle, ctypes.byref(info), None, 0)
        if not info.has_plan or info.point_count == 0:
            return info, []
        capacity = info.point_count
        points = (ctypes.c_double * (3 * capacity))()
        _lib.ct_tracker_get_plan(self.handle, ctypes.byref(info), points, capacity)
        n = min(capacity, info.point_count)
        return info, [tuple(points[3 * i:3 * i + 3]) for i in range(n)]

    def debug(self):
        """What the tracker keeps for debug drawing (ct_tracker_get_debug), as a dict:
        has_plan, viewpoints [(x, y, z)] and goal_viewpoint (an index, -1 without a plan),
        goal_position, tracks [(cost, [(x, y, z), ...])] cheapest first, target_centre,
        target_radius, distance_range (min, max), sight_rays [((x, y, z), (x, y, z),
        RayClass)], view_guard_offset and view_guard_active. Two calls: the counts, then
        the data into buffers of those sizes."""
        d = DebugDraw()
        _lib.ct_tracker_get_debug(self.handle, ctypes.byref(d))
        viewpoints = (ctypes.c_double * (3 * d.viewpoint_count))()
        points = (ctypes.c_double * (3 * d.track_count * d.points_per_track))()
        rays = (ctypes.c_double * (6 * d.sight_ray_count))()
        classes = (ctypes.c_uint8 * d.sight_ray_count)()
        d.viewpoint_positions, d.viewpoint_capacity = viewpoints, d.viewpoint_count
        d.track_points, d.track_point_capacity = points, d.track_count * d.points_per_track
        d.sight_ray_points, d.sight_ray_classes = rays, classes
        d.sight_ray_capacity = d.sight_ray_count
        _lib.ct_tracker_get_debug(self.handle, ctypes.byref(d))

        def xyz(buffer, i):
            return tuple(buffer[3 * i:3 * i + 3])
        per = d.points_per_track
        return {
            "has_plan": bool(d.has_plan),
            "viewpoints": [xyz(viewpoints, i) for i in range(d.viewpoint_count)],
            "goal_viewpoint": d.goal_viewpoint,
            "goal_position": tuple(d.goal_position),
            "tracks": [(d.track_costs[t], [xyz(points, t * per + k) for k in range(per)])
                       for t in range(d.track_count)],
            "target_centre": tuple(d.target_centre),
            "target_radius": d.target_radius,
            "distance_range": (d.distance_min, d.distance_max),
            "sight_rays": [(xyz(rays, 2 * i), xyz(rays, 2 * i + 1), RayClass(classes[i]))
                           for i in range(d.sight_ray_count)],
            "view_guard_offset": tuple(d.view_guard_offset),
            "view_guard_active": bool(d.view_guard_active),
        }

    def config(self):
        """The effective configuration, defaults included, as a dict (ct_tracker_get_config)."""
        length = ctypes.c_size_t(0)
        _lib.ct_tracker_get_config(self.handle, None, 0, ctypes.byref(length))
        text = ctypes.create_string_buffer(length.value)
        _lib.ct_tracker_get_config(self.handle, text, length.value, ctypes.byref(length))
        return json.loads(text.value.decode("utf-8"))

    def set_config(self, config):
        """Changes run-time settings (ct_tracker_set_config): config is a dict or JSON text.
        Nothing changes on an error; a creation-only key raises with the key named."""
        text = config if isinstance(config, str) else json.dumps(config)
        _lib.ct_tracker_set_config(self.handle, text.encode("utf-8"))

    def set_viewpoints(self, viewpoints):
        """viewpoints: (distance m, elevation deg, azimuth deg) triples in priority order."""
        arr, n = _array(ctypes.c_double, viewpoints, "viewpoints", 3)
        _lib.ct_tracker_set_viewpoints(self.handle, arr, n)

    def set_prediction(self, positions, step_s):
        """The host's own prediction: the target's base at now + i * step_s."""
        arr, n = _array(ctypes.c_double, positions, "positions", 3)
        _lib.ct_tracker_set_prediction(self.handle, arr, n, step_s)

    def set_predictor(self, predictor):
        """predictor: a PredictorKind or its name ("bullet", "host", "constant_velocity")."""
        _lib.ct_tracker_set_predictor(self.handle, _enum_value(PredictorKind, predictor, "predictor"))

    def set_look_input(self, yaw=0.0, pitch=0.0, zoom=0.0, mode=LookMode.RATE):
        """The player's look request (ct_tracker_set_look_input), applied from the next
        update. mode RATE (a stick: rad/s, held until the next call) or DELTA (a mouse: rad,
        added up until an update spends them); a LookMode or its name ("rate", "delta").
        Positive yaw turns the view right, positive pitch raises the camera, positive zoom
        (a natural log of the distance's factor) moves it out."""
        look = LookInput(mode=_enum_value(LookMode, mode, "mode"), yaw=yaw, pitch=pitch, zoom=zoom)
        _lib.ct_tracker_set_look_input(self.handle, ctypes.byref(look))
