# SPDX-License-Identifier: MIT
"""Checks the layout of the Unity package com.cinetrack.camera, as Unity's Package Manager
needs it, without Unity:

    check_package_layout.py --source PACKAGE_DIR VERSION
        the folder in git (engines/unity/com.cinetrack.camera): the files scripts/package.sh
        copies in may be missing, their .meta files may not
    check_package_layout.py --tarball TARBALL VERSION BINDING_DIR
        the package inside the release tarball, complete, its C# files identical to the
        binding's (capi/bindings/csharp: one source in git)

What is checked: package.json is valid JSON with the fields the Package Manager reads
(name in reverse-domain form, version = VERSION, displayName, description, unity as
YYYY.N, samples pointing at folders under Samples~/); every .asmdef is valid JSON with a
name; every file and folder outside Samples~ has a .meta beside it and every .meta has its
asset; every .meta has fileFormatVersion 2 and a 32-digit hex GUID, and no GUID is used
twice; folder metas say folderAsset; each plugin's .meta enables it for the Linux editor
and the Linux x86-64 player. Exits 1 with every problem listed."""
import filecmp
import json
import os
import re
import sys
import tarfile
import tempfile

# What scripts/package.sh copies into the package; the source folder has their .meta only.
COPIED = {"Runtime/Cinetrack.cs", "Runtime/CinetrackUnity.cs", "LICENSE.md",
          "THIRD_PARTY_NOTICES.md", "CHANGELOG.md"}
COPIED_PATTERN = re.compile(r"^Plugins/x86_64/[^/]+\.so$")


def check(package, version, source, binding_dir):
    problems = []

    def problem(text):
        problems.append(text)

    manifest_path = os.path.join(package, "package.json")
    try:
        with open(manifest_path) as f:
            manifest = json.load(f)
    except (OSError, ValueError) as e:
        return ["package.json: %s" % e]
    if not re.match(r"^com\.[a-z0-9-]+(\.[a-z0-9-]+)+$", str(manifest.get("name", ""))):
        problem("package.json: name %r is not a lower-case reverse-domain name" % manifest.get("name"))
    if manifest.get("version") != version:
        problem("package.json: version %r, the project is %s" % (manifest.get("version"), version))
    for field in ("displayName", "description", "license"):
        if not isinstance(manifest.get(field), str) or not manifest[field]:
            problem("package.json: %s missing or empty" % field)
    if not re.match(r"^\d{4}\.\d+$", str(manifest.get("unity", ""))):
        problem("package.json: unity %r is not a Unity version such as 2021.3" % manifest.get("unity"))
    samples = manifest.get("samples", [])
    if not samples:
        problem("package.json: no samples")
    for sample in samples:
        path = sample.get("path", "")
        if not path.startswith("Samples~/") or not os.path.isdir(os.path.join(package, path)):
            problem("package.json: sample path %r is not a folder under Samples~/" % path)
        if not sample.get("displayName") or not sample.get("description"):
            problem("package.json: sample %r needs displayName and description" % path)

    guids = {}
    for folder, dirs, files in os.walk(package):
        rel_folder = os.path.relpath(folder, package)
        rel_folder = "" if rel_folder == "." else rel_folder + "/"
        # Unity does not import folders ending in ~ (the samples are copied into Assets).
        dirs[:] = sorted(d for d in dirs if not d.endswith("~") and not d.startswith("."))
        names = set(files) | set(dirs)
        for name in sorted(dirs) + sorted(f for f in files if not f.endswith(".meta")):
            if name + ".meta" not in names:
                problem("%s%s has no .meta" % (rel_folder, name))
        for meta in sorted(f for f in files if f.endswith(".meta")):
            asset = meta[:-len(".meta")]
            rel_asset = rel_folder + asset
            if asset not in names and not (source and (rel_asset in COPIED or COPIED_PATTERN.match(rel_asset))):
                problem("%s%s has no asset %s" % (rel_folder, meta, asset))
            with open(os.path.join(folder, meta)) as f:
                text = f.read()
            if not text.startswith("fileFormatVersion: 2\n"):
                problem("%s%s: does not start with fileFormatVersion: 2" % (rel_folder, meta))
            m = re.search(r"^guid: ([0-9a-f]{32})$", text, re.M)
            if not m:
                problem("%s%s: no 32-digit hex guid" % (rel_folder, meta))
                continue
            if m.group(1) in guids:
                problem("%s%s: guid %s is also %s's" % (rel_folder, meta, m.group(1), guids[m.group(1)]))
            guids[m.group(1)] = rel_folder + meta
            is_folder = asset in dirs or (source and os.path.isdir(os.path.join(folder, asset)))
            if is_folder != ("folderAsset: yes" in text):
                problem("%s%s: folderAsset: yes must be there exactly for a folder" % (rel_folder, meta))
            if asset.endswith(".so"):
                if "PluginImporter:" not in text:
                    problem("%s%s: not a PluginImporter" % (rel_folder, meta))
                linux = re.search(r"Standalone: Linux64\n    second:\n      enabled: 1\n      settings:\n        CPU: x86_64", text)
                editor = re.search(r"Editor: Editor\n    second:\n      enabled: 1\n(?:.*\n)*?        OS: Linux", text)
                if not linux or not editor:
                    problem("%s%s: the plugin must be enabled for the Linux x86_64 player and the Linux editor"
                            % (rel_folder, meta))
            if asset.endswith(".asmdef"):
                path = os.path.join(folder, asset)
                if os.path.exists(path):
                    try:
                        with open(path) as f:
                            asmdef = json.load(f)
                        if not asmdef.get("name"):
                            problem("%s: no name" % rel_asset)
                    except ValueError as e:
                        problem("%s: not valid JSON: %s" % (rel_asset, e))
    if not any(f.endswith(".asmdef") for _, _, fs in os.walk(os.path.join(package, "Runtime")) for f in fs):
        problem("Runtime/ has no .asmdef")

    if not source:
        for rel in sorted(COPIED):
            if not os.path.isfile(os.path.join(package, rel)):
                problem("%s missing from the assembled package" % rel)
        if not os.path.isfile(os.path.join(package, "Plugins/x86_64/libcinetrack.so")):
            problem("Plugins/x86_64/libcinetrack.so missing from the assembled package")
        for name in ("Cinetrack.cs", "CinetrackUnity.cs"):
            ours = os.path.join(package, "Runtime", name)
            if os.path.isfile(ours) and not filecmp.cmp(ours, os.path.join(binding_dir, name), shallow=False):
                problem("Runtime/%s differs from %s/%s: the binding has one source" % (name, binding_dir, name))
    return problems


def main(argv):
    if len(argv) >= 3 and argv[0] == "--source":
        package, version, binding_dir, source = argv[1], argv[2], None, True
        problems = check(package, version, source, binding_dir)
    elif len(argv) >= 4 and argv[0] == "--tarball":
        tarball, version, binding_dir = argv[1], argv[2], argv[3]
        with tempfile.TemporaryDirectory() as work:
            with tarfile.open(tarball) as t:
                t.extractall(work)
            tops = os.listdir(work)
            package = os.path.join(work, tops[0], "unity", "com.cinetrack.camera")
            if len(tops) != 1 or not os.path.isdir(package):
                print("the tarball has no unity/com.cinetrack.camera under one top folder", file=sys.stderr)
                return 1
            problems = check(package, version, False, binding_dir)
    else:
        print(__doc__, file=sys.stderr)
        return 2
    for p in problems:
        print("unity package: " + p, file=sys.stderr)
    if problems:
        return 1
    print("unity package: layout as the Package Manager needs it (%s)" % ("source" if argv[0] == "--source" else "tarball"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
