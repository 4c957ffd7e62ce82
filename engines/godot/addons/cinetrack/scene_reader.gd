# Reads a Godot 3 scene into the triangles CinetrackCamera's native glue gives cinetrack.
# The glue calls these with the camera node; every triangle is in Godot's winding
# (clockwise seen from outside) and the glue reverses it.
#
# What counts as the scene (the camera's scene_layers mask applies to every body):
#   - StaticBody: its collision shapes, in world space (read once, by read_static);
#   - CSGShape roots and MeshInstances outside any collision object: their meshes, in
#     world space (read once); a MeshInstance under a body is that body's looks, and
#     the body's shapes stand for it;
#   - KinematicBody and RigidBody: their shapes in the body's own frame, with the body's
#     global transform and velocity each frame (read_bodies).
# The target node and everything under it are left out.
# Shapes read: BoxShape, SphereShape, CapsuleShape, CylinderShape, ConcavePolygonShape,
# PlaneShape (a square 2 km on a side) and HeightMapShape. Skipped with one warning each:
# ConvexPolygonShape (Godot 3.2 gives scripts its points but not its faces, and no hull
# builder) and RayShape (a ray, no surface).
extends Reference

var _body_shapes = {}  # instance id -> PoolVector3Array in the body's frame
var _warned = {}
var _static = PoolVector3Array()  # read_static's accumulator (pool arrays pass by value)


func read_target(camera):
	var t = _target(camera)
	if t == null or not (t is Spatial):
		return null
	return t.global_transform.origin


func read_static(camera):
	_static = PoolVector3Array()
	_collect_static(camera.get_tree().root, _target(camera), camera.scene_layers, false)
	return _static


func read_bodies(camera):
	var bodies = []
	_collect_moving(camera.get_tree().root, _target(camera), camera.scene_layers, bodies)
	var out = []
	for b in bodies:
		var id = b.get_instance_id()
		if not _body_shapes.has(id):
			_body_shapes[id] = _shapes_of(b, Transform.IDENTITY)
		var lin = null
		var ang = null
		if b is RigidBody:
			lin = b.linear_velocity
			ang = b.angular_velocity
		out.append([id, _body_shapes[id], b.global_transform, lin, ang])
	return out


func _target(camera):
	if camera.target == NodePath():
		return null
	return camera.get_node_or_null(camera.target)


func _collect_static(node, target, mask, under_body):
	if node == target:
		return
	if node is StaticBody:
		if node.collision_layer & mask:
			_static.append_array(_shapes_of(node, node.global_transform))
		under_body = true
	elif node is CollisionObject:
		under_body = true
	elif node is CSGShape:
		if node.is_root_shape() and (not node.use_collision or node.collision_layer & mask):
			var meshes = node.get_meshes()
			if meshes.size() >= 2 and meshes[1] != null:
				_static.append_array(_mesh_faces(meshes[1], node.global_transform * meshes[0]))
		return  # its children are operands of the one mesh
	elif node is MeshInstance and not under_body and node.mesh != null:
		_static.append_array(_mesh_faces(node.mesh, node.global_transform))
	for c in node.get_children():
		_collect_static(c, target, mask, under_body)


func _collect_moving(node, target, mask, out):
	if node == target:
		return
	if (node is KinematicBody or node is RigidBody) and node.collision_layer & mask:
		out.append(node)
	for c in node.get_children():
		_collect_moving(c, target, mask, out)


# Every shape of a collision object, in the frame `base` * (the object's own frame).
func _shapes_of(body, base):
	var out = PoolVector3Array()
	for owner_id in body.get_shape_owners():
		if body.is_shape_owner_disabled(owner_id):
			continue
		var xf = base * body.shape_owner_get_transform(owner_id)
		for i in range(body.shape_owner_get_shape_count(owner_id)):
			out.append_array(shape_faces(body.shape_owner_get_shape(owner_id, i), xf))
	return out


# A shape's surface as triangles in Godot's winding, transformed by xf; empty for a shape
# this reader does not read.
func shape_faces(shape, xf):
	var mesh = null
	if shape is BoxShape:
		mesh = CubeMesh.new()
		mesh.size = shape.extents * 2.0
	elif shape is SphereShape:
		mesh = SphereMesh.new()
		mesh.radius = shape.radius
		mesh.height = shape.radius * 2.0
		mesh.radial_segments = 16
		mesh.rings = 8
	elif shape is CapsuleShape:
		mesh = CapsuleMesh.new()
		mesh.radius = shape.radius
		mesh.mid_height = shape.height
		mesh.radial_segments = 16
		mesh.rings = 4
	elif shape is CylinderShape:
		mesh = CylinderMesh.new()
		mesh.top_radius = shape.radius
		mesh.bottom_radius = shape.radius
		mesh.height = shape.height
		mesh.radial_segments = 16
		mesh.rings = 1
	elif shape is ConcavePolygonShape:
		return _transformed(shape.get_faces(), xf)
	elif shape is PlaneShape:
		return _transformed(_plane_faces(shape.plane), xf)
	elif shape is HeightMapShape:
		return _transformed(_height_map_faces(shape), xf)
	else:
		var kind = shape.get_class()
		if not _warned.has(kind):
			_warned[kind] = true
			push_warning("cinetrack: %s is not read as scene geometry" % kind)
		return PoolVector3Array()
	return _mesh_faces(mesh, xf)


# An infinite plane as a square of PLANE_HALF_SIZE m each way round the point of the plane
# nearest the shape's origin, its front face on the normal's side (Godot's winding:
# clockwise seen from the front, so (b - a) x (c - a) points behind).
const PLANE_HALF_SIZE = 1000.0


func _plane_faces(plane):
	var n = plane.normal.normalized()
	var centre = n * plane.d
	var u = n.cross(Vector3.UP if abs(n.y) < 0.9 else Vector3.RIGHT).normalized() * PLANE_HALF_SIZE
	var v = n.cross(u)  # u, v, n right-handed
	var a = centre - u - v
	var b = centre + u - v
	var c = centre + u + v
	var d = centre - u + v
	# (b - a) x (d - a) is along u x v = n: the reverse order is Godot's front.
	return PoolVector3Array([a, d, c, a, c, b])


# A height map as Godot's physics builds it: map_width x map_depth heights, one metre
# apart, centred on the shape's origin (x = i - (width - 1) / 2, z = j - (depth - 1) / 2,
# y = map_data[j * width + i]); each cell split along its diagonal from (i + 1, j) to
# (i, j + 1), as Godot's physics does (engine.shapes checks it against intersect_ray).
# Front faces up.
func _height_map_faces(shape):
	var w = shape.map_width
	var dep = shape.map_depth
	var h = shape.map_data
	var faces = PoolVector3Array()
	if w < 2 or dep < 2 or h.size() < w * dep:
		return faces
	var x0 = (w - 1) / 2.0
	var z0 = (dep - 1) / 2.0
	for j in range(dep - 1):
		for i in range(w - 1):
			var p00 = Vector3(i - x0, h[j * w + i], j - z0)
			var p10 = Vector3(i + 1 - x0, h[j * w + i + 1], j - z0)
			var p01 = Vector3(i - x0, h[(j + 1) * w + i], j + 1 - z0)
			var p11 = Vector3(i + 1 - x0, h[(j + 1) * w + i + 1], j + 1 - z0)
			# Clockwise seen from above (+Y): (b - a) x (c - a) points down.
			faces.append_array(PoolVector3Array([p00, p10, p01, p10, p11, p01]))
	return faces


func _mesh_faces(mesh, xf):
	if mesh is PrimitiveMesh:
		# Computed on the CPU, without the visual server (headless servers keep no meshes).
		var arrays = mesh.get_mesh_arrays()
		var verts = arrays[Mesh.ARRAY_VERTEX]
		var index = arrays[Mesh.ARRAY_INDEX]
		var faces = PoolVector3Array()
		faces.resize(index.size())
		for i in range(index.size()):
			faces[i] = verts[index[i]]
		return _transformed(faces, xf)
	return _transformed(mesh.get_faces(), xf)


# Faces through xf. A mirroring xf turns clockwise into counter-clockwise: such triangles
# are put back into Godot's winding, so that the glue's one reversal holds for all.
func _transformed(faces, xf):
	var out = PoolVector3Array()
	out.resize(faces.size())
	var swap = xf.basis.determinant() < 0.0
	for i in range(0, faces.size() - 2, 3):
		out[i] = xf.xform(faces[i])
		out[i + 1] = xf.xform(faces[i + 2] if swap else faces[i + 1])
		out[i + 2] = xf.xform(faces[i + 1] if swap else faces[i + 2])
	return out
