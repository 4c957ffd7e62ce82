# The engine-side probe of a run, from Godot's own physics, after every camera has moved
# in the physics frame (process_priority 100):
#   - visibility: 64 rays from the camera to a Fibonacci set of points on the target
#     sphere (PhysicsDirectSpaceState.intersect_ray, the target's body excluded, the
#     scene's layers only); a camera closer than radius + 0.3 m to the sphere's centre
#     sees nothing (the evaluation runner's rule);
#   - inside geometry: the camera's position tested against every box, sphere, cylinder
#     and capsule shape of the scene's bodies as convex solids (Godot 3.2 has no point
#     query, and its ray casts do not report surfaces left from inside). A camera inside
#     a solid sees nothing, as in the runner, whose rays from inside read COLLIDED;
#   - the camera's position, for jerk, and the CinetrackCamera's update cost when it is one.
extends Node

const RAYS = 64
const TOO_CLOSE_MARGIN = 0.3

var camera = null
var target = null
var offset = Vector3(0, 1.2, 0)
var radius = 0.4
var mask = 1
var rows = []
var error = ""
var _unit = []
var _solids = []  # [body, shape owner transform, shape]


func _ready():
	process_priority = 100
	var golden = PI * (3.0 - sqrt(5.0))
	for i in range(RAYS):
		var y = 1.0 - (2.0 * i + 1.0) / RAYS
		var ring = sqrt(1.0 - y * y)
		_unit.append(Vector3(ring * cos(golden * i), y, ring * sin(golden * i)))
	_collect(get_tree().root)


func _collect(node):
	if node is CollisionObject and node != target and node.collision_layer & mask:
		for owner_id in node.get_shape_owners():
			for i in range(node.shape_owner_get_shape_count(owner_id)):
				_solids.append([node, node.shape_owner_get_transform(owner_id),
						node.shape_owner_get_shape(owner_id, i)])
	for c in node.get_children():
		_collect(c)


static func _inside_shape(p, shape):
	if shape is BoxShape:
		var e = shape.extents
		return abs(p.x) < e.x and abs(p.y) < e.y and abs(p.z) < e.z
	if shape is SphereShape:
		return p.length() < shape.radius
	if shape is CylinderShape:
		return abs(p.y) < shape.height / 2 and Vector2(p.x, p.z).length() < shape.radius
	if shape is CapsuleShape:  # axis along Z
		var z = clamp(p.z, -shape.height / 2, shape.height / 2)
		return (p - Vector3(0, 0, z)).length() < shape.radius
	return false


func inside_geometry(p):
	for s in _solids:
		var local = (s[0].global_transform * s[1]).affine_inverse().xform(p)
		if _inside_shape(local, s[2]):
			return true
	return false


func _physics_process(_delta):
	var cam = camera.global_transform.origin
	var centre = target.global_transform.origin + offset
	var finite = not (is_nan(cam.x) or is_nan(cam.y) or is_nan(cam.z) or is_inf(cam.x)
			or is_inf(cam.y) or is_inf(cam.z))
	if not finite and error == "":
		error = "frame %d: the camera's position is not finite" % rows.size()
	var space = camera.get_world().direct_space_state
	var bits = ""
	var visible = 0
	var inside = finite and inside_geometry(cam)
	var too_close = cam.distance_to(centre) < radius + TOO_CLOSE_MARGIN
	for u in _unit:
		var seen = false
		if finite and not too_close and not inside:
			seen = space.intersect_ray(cam, centre + radius * u, [target], mask).empty()
		bits += "1" if seen else "0"
		visible += 1 if seen else 0
	var update_ms = -1.0
	if camera.has_method("get_stats"):
		var s = camera.get_stats()
		update_ms = s.get("last_update_ms", -1.0)
		if s.get("error", "") != "" and error == "":
			error = s["error"]
	rows.append("%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%.6f,%.6f,%s" % [
		rows.size(), (rows.size() + 1) * _delta, cam.x, cam.y, cam.z, centre.x, centre.y, centre.z,
		float(visible) / RAYS, 1 if inside else 0, cam.distance_to(centre), update_ms, bits])


func write_csv(path):
	var f = File.new()
	if f.open(path, File.WRITE) != OK:
		return "cannot write " + path
	f.store_line("frame,time,cam_x,cam_y,cam_z,centre_x,centre_y,centre_z,visibility,inside,distance,update_ms,rays")
	for r in rows:
		f.store_line(r)
	f.close()
	return ""
