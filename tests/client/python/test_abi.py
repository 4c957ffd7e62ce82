# SPDX-License-Identifier: MIT
"""The Python binding mirrors cinetrack.h exactly: every function, struct field, enum value
and constant, checked against the header's text and the C compiler's struct layout."""
import ctypes
import os
import re
import subprocess
import sys
import unittest

import cinetrack

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, os.pardir, os.pardir, os.pardir))
HEADER = os.path.join(ROOT, "capi", "include", "cinetrack", "cinetrack.h")
BINDING_DIR = os.path.join(ROOT, "capi", "bindings", "python")

_CTYPES_OF = {
    "uint32_t": ctypes.c_uint32, "int32_t": ctypes.c_int32, "uint64_t": ctypes.c_uint64,
    "double": ctypes.c_double, "float": ctypes.c_float, "uint8_t": ctypes.c_uint8,
}


def header_text():
    with open(HEADER) as f:
        text = f.read()
    return re.sub(r"/\*.*?\*/", " ", text, flags=re.S)


def header_functions():
    """{name: number of parameters} of every CT_API function."""
    out = {}
    for m in re.finditer(r"CT_API\s+[\w\s\*]+?\b(ct_\w+)\s*\(([^)]*)\)\s*;", header_text()):
        params = m.group(2).strip()
        out[m.group(1)] = 0 if params in ("", "void") else len(params.split(","))
    return out


def header_structs():
    """{name: [(type, field, array length or None)]} of every typedef struct with a body."""
    out = {}
    for m in re.finditer(r"typedef struct (ct_\w+) \{(.*?)\} \1;", header_text(), flags=re.S):
        fields = []
        for decl in m.group(2).split(";"):
            decl = " ".join(decl.split())
            if not decl:
                continue
            f = re.fullmatch(r"(.+?)\s*\b(\w+)(?:\[(\d+)\])?", decl)
            fields.append((f.group(1).strip(), f.group(2), int(f.group(3)) if f.group(3) else None))
        out[m.group(1)] = fields
    return out


def header_enums():
    """{enum name: {constant: value}} without the FORCE_32BIT sentinels."""
    out = {}
    for m in re.finditer(r"typedef enum (ct_\w+) \{(.*?)\} \1;", header_text(), flags=re.S):
        values = {}
        for item in m.group(2).split(","):
            item = item.strip()
            if not item:
                continue
            name, value = [s.strip() for s in item.split("=")]
            if not name.endswith("FORCE_32BIT"):
                values[name] = int(value, 0)
        out[m.group(1)] = values
    return out


def header_defines():
    """{name: int} of the plain integer #defines."""
    out = {}
    for m in re.finditer(r"#define (CT_\w+) (.+)", header_text()):
        value = m.group(2).strip().replace("u", "")
        if re.fullmatch(r"[\d\sx<()A-Fa-f]+", value):
            out[m.group(1)] = eval(value)  # only digits, shifts and parentheses
    return out


class HeaderSyncTest(unittest.TestCase):
    def test_every_function_is_declared_with_its_arity(self):
        declared = {name: len(argtypes) for name, _, argtypes in cinetrack.PROTOTYPES}
        self.assertEqual(header_functions(), declared)
        lib = cinetrack.load_library()
        for name in declared:
            self.assertIsNotNone(getattr(lib, name).argtypes, name)

    def test_struct_fields_mirror_the_header(self):
        structs = header_structs()
        self.assertEqual(sorted(structs), sorted(cinetrack.STRUCTS))
        for name, fields in structs.items():
            mirror = cinetrack.STRUCTS[name]._fields_
            self.assertEqual([f[1] for f in fields], [f[0] for f in mirror], name)
            for (ctype, field, length), (_, pytype) in zip(fields, mirror):
                if ctype in _CTYPES_OF:
                    want = _CTYPES_OF[ctype] * length if length else _CTYPES_OF[ctype]
                    self.assertEqual(ctypes.sizeof(want), ctypes.sizeof(pytype), name + "." + field)
                    base = pytype._type_ if length else pytype
                    self.assertIs(base, _CTYPES_OF[ctype], name + "." + field)
                    if length:
                        self.assertEqual(pytype._length_, length, name + "." + field)

    def test_layout_matches_the_c_compiler(self):
        layout_tool = os.environ.get("CINETRACK_ABI_LAYOUT")
        if not layout_tool:
            self.skipTest("CINETRACK_ABI_LAYOUT (the abi_layout program) not set")
        lines = subprocess.run([layout_tool], check=True, capture_output=True, text=True).stdout.split("\n")
        seen = set()
        for line in filter(None, lines):
            parts = line.split()
            if parts[0] == "struct":
                self.assertEqual(ctypes.sizeof(cinetrack.STRUCTS[parts[1]]), int(parts[2]), parts[1])
            else:
                struct, field, offset, size = parts[1], parts[2], int(parts[3]), int(parts[4])
                descriptor = getattr(cinetrack.STRUCTS[struct], field)
                self.assertEqual((descriptor.offset, descriptor.size), (offset, size), struct + "." + field)
                seen.add((struct, field))
        every = {(s, f[1]) for s, fields in header_structs().items() for f in fields}
        self.assertEqual(every, seen, "abi_layout.c does not print every field of the header")

    def test_enums_and_constants(self):
        enums = header_enums()
        mirrors = {"ct_status": (cinetrack.Status, "CT_"), "ct_backend_kind": (cinetrack.BackendKind, "CT_BACKEND_"),
                   "ct_log_level": (cinetrack.LogLevel, "CT_LOG_"), "ct_ray_class": (cinetrack.RayClass, "CT_RAY_"),
                   "ct_predictor_kind": (cinetrack.PredictorKind, "CT_PREDICTOR_"),
                   "ct_cut_reason": (cinetrack.CutReason, "CT_CUT_"),
                   "ct_look_mode": (cinetrack.LookMode, "CT_LOOK_"),
                   "ct_look_state": (cinetrack.LookState, "CT_LOOK_STATE_")}
        self.assertEqual(sorted(enums), sorted(mirrors))
        for name, values in enums.items():
            enum_type, prefix = mirrors[name]
            self.assertEqual({prefix + m.name: m.value for m in enum_type}, values, name)
        defines = header_defines()
        for name, value in defines.items():
            if name.startswith("CT_VERSION_") or name.startswith("CT_MAX_") or name.startswith("CT_INSTANCE_"):
                self.assertEqual(getattr(cinetrack, name[3:]), value, name)
        self.assertEqual(cinetrack.VERSION, cinetrack.make_version(defines["CT_VERSION_MAJOR"],
                                                                   defines["CT_VERSION_MINOR"],
                                                                   defines["CT_VERSION_PATCH"]))

    def test_library_version_matches_the_header(self):
        self.assertEqual(cinetrack.load_library().ct_version(), cinetrack.VERSION)
        self.assertEqual(cinetrack.version(), (cinetrack.VERSION_MAJOR, cinetrack.VERSION_MINOR,
                                               cinetrack.VERSION_PATCH))
        with self.assertRaises(cinetrack.VersionMismatchError):
            cinetrack._check_version(cinetrack.make_version(cinetrack.VERSION_MAJOR + 1, 0, 0))
        cinetrack._check_version(cinetrack.VERSION)

    def test_status_names(self):
        lib = cinetrack.load_library()
        for status in cinetrack.Status:
            self.assertEqual(lib.ct_status_name(status).decode(), "CT_" + status.name)

    def test_struct_size_is_filled(self):
        for cls in cinetrack.STRUCTS.values():
            self.assertEqual(cls().struct_size, ctypes.sizeof(cls))


class LoadingTest(unittest.TestCase):
    def run_python(self, code, env):
        full_env = dict(os.environ)
        full_env.update(env)
        full_env["PYTHONPATH"] = BINDING_DIR
        return subprocess.run([sys.executable, "-c", code], env=full_env, capture_output=True, text=True)

    def test_missing_library_gives_a_clear_error(self):
        result = self.run_python("import cinetrack; cinetrack.load_library()",
                                 {"CINETRACK_LIBRARY": "/nonexistent/libcinetrack.so"})
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("LibraryNotFoundError", result.stderr)
        self.assertIn("CINETRACK_LIBRARY=/nonexistent/libcinetrack.so", result.stderr)

    def test_environment_variable_is_used(self):
        path = cinetrack.library_path() or os.environ.get("CINETRACK_LIBRARY")
        if not path:
            self.skipTest("no library path known")
        result = self.run_python("import cinetrack; print(cinetrack.version(), cinetrack.library_path())",
                                 {"CINETRACK_LIBRARY": path})
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn(path, result.stdout)

    def test_import_does_not_load(self):
        # Importing must not fail without a library: the error comes with first use.
        result = self.run_python("import cinetrack; print(cinetrack.library_path())",
                                 {"CINETRACK_LIBRARY": "/nonexistent/libcinetrack.so"})
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(result.stdout.strip(), "None")


if __name__ == "__main__":
    unittest.main()
