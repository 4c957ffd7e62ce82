# The moving bodies test: CinetrackCamera's scene follows a RigidBody (falling onto a
# floor) and a KinematicBody (sliding by crate_mover.gd) as DYNAMIC instances, and drops
# a body that leaves the tree. At 2 s, rays through each body where it is now read
# OCCLUDED and rays through where it started read VISIBLE; after the crate is freed, its
# place reads VISIBLE and the camera counts one body. Exits 0 when all of it holds.
#
#   godot3-server --path PROJECT -s res://tests/bodies.gd
extends SceneTree

const OCCLUDED = 1
const VISIBLE = 0

var _camera = null
var _rigid = null
var _crate = null
var _frames = 0
var _failed = 0
var _crate_last = Vector3()


func _box_body(body, extents, at):
	var shape = CollisionShape.new()
	shape.shape = BoxShape.new()
	shape.shape.extents = extents
	body.add_child(shape)
	body.transform = Transform(Basis(), at)
	return body


func _init():
	var level = Spatial.new()
	root.add_child(level)
	level.add_child(_box_body(StaticBody.new(), Vector3(10, 0.5, 10), Vector3(0, -0.5, 0)))
	_rigid = _box_body(RigidBody.new(), Vector3(0.5, 0.5, 0.5), Vector3(0, 3, 0))
	level.add_child(_rigid)
	_crate = _box_body(KinematicBody.new(), Vector3(0.5, 0.5, 0.5), Vector3(5, 1, 0))
	_crate.set_script(load("res://tests/crate_mover.gd"))
	_crate.amplitude = 2.0
	_crate.period = 5.0
	level.add_child(_crate)
	var target = Spatial.new()
	target.transform = Transform(Basis(), Vector3(0, 0, 30))
	level.add_child(target)
	_camera = Camera.new()
	_camera.set_script(load("res://addons/cinetrack/cinetrack_camera.gdns"))
	level.add_child(_camera)
	_camera.target = _camera.get_path_to(target)
	_camera.config_json = "{\"threads\": {\"async\": false}}"


func _through(p):  # a ray along z through p
	return [p + Vector3(0, 0, 5), p - Vector3(0, 0, 5)]


func _check(name, cases):
	var origins = PoolVector3Array()
	var targets = PoolVector3Array()
	for c in cases:
		origins.append(c[0][0])
		targets.append(c[0][1])
	var got = _camera.classify_rays(origins, targets)
	for i in range(cases.size()):
		var ok = got.size() == cases.size() and got[i] == cases[i][1]
		_failed += 0 if ok else 1
		print("bodies.gd: %s, %s: %s" % [name, cases[i][2], "ok" if ok else "got %s" % [got]])


func _iteration(_delta):
	_frames += 1
	if _frames == 120:
		var rigid = _rigid.global_transform.origin
		_crate_last = _crate.global_transform.origin
		var stats = _camera.get_stats()
		var ok = stats["bodies"] == 2 and stats["error"] == ""
		_failed += 0 if ok else 1
		print("bodies.gd: 2 bodies tracked: %s (%d, '%s'); rigid at %s, crate at %s" % [
				"ok" if ok else "no", stats["bodies"], stats["error"], rigid, _crate_last])
		_check("at 2 s", [
			[_through(rigid), OCCLUDED, "the RigidBody where it lies"],
			[_through(Vector3(0, 3, 0)), VISIBLE, "where the RigidBody started"],
			[_through(_crate_last), OCCLUDED, "the KinematicBody where it is"],
			[_through(Vector3(5, 1, 0)), VISIBLE, "where the KinematicBody started"]])
		_crate.queue_free()
	if _frames == 123:
		var stats = _camera.get_stats()
		var ok = stats["bodies"] == 1
		_failed += 0 if ok else 1
		print("bodies.gd: the freed crate is dropped: %s (%d bodies)" % ["ok" if ok else "no", stats["bodies"]])
		_check("after the crate is freed", [[_through(_crate_last), VISIBLE, "its last place"]])
		quit(1 if _failed > 0 else 0)
		return true
	return false
