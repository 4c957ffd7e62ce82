# The winding test: Godot's front faces are clockwise seen from outside, cinetrack's
# counter-clockwise, and the glue reverses every triangle it reads. Through a
# CinetrackCamera's own scene, a ray from outside through a Godot box must read OCCLUDED
# (a front face first) and a ray from inside it COLLIDED (a back face first); unreversed
# triangles read the other way round. Both routes in are checked: a StaticBody's
# BoxShape and a MeshInstance's CubeMesh, and a CubeMesh whose transform mirrors. Then a
# box added to the level is seen only after refresh_static() (VISIBLE before, OCCLUDED
# after). Exits 0 when every ray reads as it should.
#
#   godot3-server --path PROJECT -s res://tests/winding.gd
extends SceneTree

const OCCLUDED = 1
const COLLIDED = 2

var _camera = null
var _frames = 0
var _level = null
var _failed = 0


func _init():
	var level = Spatial.new()
	_level = level
	root.add_child(level)
	var body = StaticBody.new()
	var shape = CollisionShape.new()
	shape.shape = BoxShape.new()  # extents 1: the box from -1 to 1, at the origin
	body.add_child(shape)
	level.add_child(body)
	var mesh = MeshInstance.new()
	mesh.mesh = CubeMesh.new()  # size 2, at x = 10
	mesh.transform = Transform(Basis(), Vector3(10, 0, 0))
	level.add_child(mesh)
	var mirrored = MeshInstance.new()
	mirrored.mesh = CubeMesh.new()  # size 2, at x = 30, mirrored in x
	mirrored.transform = Transform(Basis().scaled(Vector3(-1, 1, 1)), Vector3(30, 0, 0))
	level.add_child(mirrored)
	var target = Spatial.new()
	target.transform = Transform(Basis(), Vector3(0, 0, 20))
	level.add_child(target)
	_camera = Camera.new()
	_camera.set_script(load("res://addons/cinetrack/cinetrack_camera.gdns"))
	level.add_child(_camera)
	_camera.target = _camera.get_path_to(target)
	_camera.config_json = "{\"threads\": {\"async\": false}}"


func _iteration(_delta):
	_frames += 1
	if _frames == 3:  # the camera's first physics frame has read and committed the scene
		_check_winding()
		var late = StaticBody.new()
		var shape = CollisionShape.new()
		shape.shape = BoxShape.new()
		late.add_child(shape)
		late.transform = Transform(Basis(), Vector3(20, 0, 0))
		_level.add_child(late)
		_failed += _check([["a box added later, before refresh_static", Vector3(20, 0, 5), Vector3(20, 0, -5), 0]])
		_camera.refresh_static()
	if _frames == 6:
		_failed += _check([["a box added later, after refresh_static", Vector3(20, 0, 5), Vector3(20, 0, -5), OCCLUDED]])
		quit(1 if _failed > 0 else 0)
		return true
	return false


func _check_winding():
	_failed += _check([
		["BoxShape, from outside", Vector3(0, 0, 5), Vector3(0, 0, -5), OCCLUDED],
		["BoxShape, from inside", Vector3(0, 0.2, 0.1), Vector3(0, 0.2, 5), COLLIDED],
		["CubeMesh, from outside", Vector3(10, 5, 0), Vector3(10, -5, 0), OCCLUDED],
		["CubeMesh, from inside", Vector3(10.1, 0, 0.2), Vector3(15, 0, 0.2), COLLIDED],
		["mirrored CubeMesh, from outside", Vector3(30, 5, 0), Vector3(30, -5, 0), OCCLUDED],
		["mirrored CubeMesh, from inside", Vector3(30.1, 0, 0.2), Vector3(35, 0, 0.2), COLLIDED]])


# Classifies each case's ray through the camera's scene; the number that read wrong.
func _check(cases):
	return load("res://tests/ray_cases.gd").check(_camera, cases, "winding.gd")
