# SPDX-License-Identifier: MIT
# The ray cases of the winding and shapes tests: each case is [name, origin, target,
# expected class], classified through a CinetrackCamera's scene.
extends Reference

const NAMES = ["VISIBLE", "OCCLUDED", "COLLIDED"]


# Prints each case's class under tag; returns how many read wrong (all of them when the
# camera gave no answer).
static func check(camera, cases, tag):
	var origins = PoolVector3Array()
	var targets = PoolVector3Array()
	for c in cases:
		origins.append(c[1])
		targets.append(c[2])
	var got = camera.classify_rays(origins, targets)
	if got.size() != cases.size():
		printerr("%s: classify_rays gave %d classes for %d rays (%s)" % [tag, got.size(), cases.size(), camera.get_stats()["error"]])
		return cases.size()
	var failed = 0
	for i in range(cases.size()):
		var ok = got[i] == cases[i][3]
		failed += 0 if ok else 1
		print("%s: %s reads %s (%s)" % [tag, cases[i][0], NAMES[got[i]], "ok" if ok else "expected " + NAMES[cases[i][3]]])
	return failed
