# The collision shapes the scene reader turns into triangles beyond the primitives and
# meshes (scene_reader.gd): a PlaneShape and a HeightMapShape on StaticBodies. Through a
# CinetrackCamera's own scene, a ray into each from its front side reads OCCLUDED and one
# from behind COLLIDED; and the height map's surface stands where Godot's own physics has
# it: at points on each side of either diagonal of every cell, a ray from above that stops 5 cm
# above the height Godot's intersect_ray finds reads VISIBLE, one that stops 5 cm below it
# OCCLUDED. Exits 0 when every ray reads as it should.
#
#   godot3-server --path PROJECT -s res://tests/shapes.gd
extends SceneTree

const VISIBLE = 0
const OCCLUDED = 1
const COLLIDED = 2
const MAP_AT = Vector3(100, 3, -20)  # the height map body's origin

var _camera = null
var _frames = 0
var _failed = 0


func _init():
	var level = Spatial.new()
	root.add_child(level)
	# A plane 50 m below everything else, facing up; its body turned about Y and moved,
	# which must not tilt it.
	var plane = PlaneShape.new()
	plane.plane = Plane(Vector3.UP, -50.0)
	_add_body(level, plane, Transform(Basis(Vector3.UP, 0.7), Vector3(3, 0, 4)))
	# A 5 x 4 height map with every cell bent, on a body moved off the origin.
	var map = HeightMapShape.new()
	map.map_width = 5
	map.map_depth = 4
	map.map_data = PoolRealArray([0.0, 1.0, 0.2, 1.5, 0.3,
			0.8, -0.4, 1.2, 0.1, 0.9,
			0.2, 1.4, -0.6, 0.7, 1.1,
			1.0, 0.0, 0.9, -0.3, 0.4])
	_add_body(level, map, Transform(Basis(), MAP_AT))
	var target = Spatial.new()
	target.transform = Transform(Basis(), Vector3(0, 0, 40))
	level.add_child(target)
	_camera = Camera.new()
	_camera.set_script(load("res://addons/cinetrack/cinetrack_camera.gdns"))
	level.add_child(_camera)
	_camera.target = _camera.get_path_to(target)
	_camera.config_json = "{\"threads\": {\"async\": false}}"


func _add_body(level, shape, xf):
	var body = StaticBody.new()
	var cs = CollisionShape.new()
	cs.shape = shape
	body.add_child(cs)
	body.transform = xf
	level.add_child(body)


func _iteration(_delta):
	_frames += 1
	if _frames < 3:  # the camera's first physics frame has read and committed the scene
		return false
	var cases = [
		["PlaneShape, from its front", Vector3(7, -45, 2), Vector3(7, -55, 2), OCCLUDED],
		["PlaneShape, from behind", Vector3(-300, -55, 200), Vector3(-300, -45, 200), COLLIDED],
		["HeightMapShape, from above", MAP_AT + Vector3(0.3, 10, 0.2), MAP_AT + Vector3(0.3, -10, 0.2), OCCLUDED],
		["HeightMapShape, from below", MAP_AT + Vector3(0.3, -10, 0.2), MAP_AT + Vector3(0.3, 10, 0.2), COLLIDED]]
	var space = root.get_world().direct_space_state
	for j in range(3):
		for i in range(4):
			# A point on each side of each diagonal a cell could be split along.
			for inner in [Vector2(0.3, 0.2), Vector2(0.8, 0.6), Vector2(0.2, 0.6), Vector2(0.6, 0.9)]:
				var local = Vector3(i - 2.0 + inner.x, 0, j - 1.5 + inner.y)
				var top = MAP_AT + local + Vector3(0, 10, 0)
				var hit = space.intersect_ray(top, MAP_AT + local + Vector3(0, -10, 0))
				if hit.empty():
					printerr("shapes.gd: Godot's physics finds no height map at %s" % str(local))
					_failed += 1
					continue
				var y = hit["position"].y
				var name = "height map cell (%d, %d) at %s, Godot's height %.3f" % [i, j, str(local), y - MAP_AT.y]
				cases.append([name + ", stopping above", top, Vector3(top.x, y + 0.05, top.z), VISIBLE])
				cases.append([name + ", stopping below", top, Vector3(top.x, y - 0.05, top.z), OCCLUDED])
	_failed += _check(cases)
	quit(1 if _failed > 0 else 0)
	return true


# Classifies each case's ray through the camera's scene; the number that read wrong.
func _check(cases):
	return load("res://tests/ray_cases.gd").check(_camera, cases, "shapes.gd")
