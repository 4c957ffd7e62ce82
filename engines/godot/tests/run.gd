# One engine test run: a level, one camera, the target's scripted walk, the probe.
#
#   godot3-server --path PROJECT -s res://tests/run.gd -- --level NAME --camera KIND
#                 --csv FILE [--seconds S] [--triangles FILE] [--config JSON]
#
# KIND: cinetrack (CinetrackCamera with its defaults and threads.async false, unless --config
# gives other JSON), cinetrack_close (the same with tests/close_viewpoints.json: the
# default viewpoints and two closer ones, 2.5 m behind and 3 m ahead, for levels whose
# walls stand nearer than 4 m), spring_arm (SpringArm, 4 m, with a Camera child) or clipped
# (ClippedCamera 4 m behind the pivot); both engine cameras hang from a pivot at the
# target sphere's centre turned with the target, every other property at the engine's
# default. --frames DIR writes every --every N-th (default 30) physics frame the engine drew
# to DIR/frame_<frame>.png (godot3 with a display, not the server), with a light, an
# environment and a red capsule for the target added to the level. --triangles writes the scene as CinetrackCamera's reader sees it (one triangle
# a line, 9 numbers, Godot's winding). Exits 0 when the run played through with finite
# poses, else prints why and exits 1.
extends SceneTree

const OFFSET = Vector3(0, 1.2, 0)
const RADIUS = 0.4

var _opts = {"seconds": "30", "config": "{\"threads\": {\"async\": false}}"}
var _frames = 0
var _probe = null
var _camera = null


func _init():
	var args = OS.get_cmdline_args()
	for i in range(args.size() - 1):
		if args[i].begins_with("--") and args[i] != "--":
			_opts[args[i].substr(2)] = args[i + 1]
	for key in ["level", "camera", "csv"]:
		if not _opts.has(key):
			_fail("--%s is required" % key)
			return
	if _opts.has("triangles") and not _opts["camera"].begins_with("cinetrack"):
		_fail("--triangles reads the scene through a CinetrackCamera: use --camera cinetrack")
		return
	var packed = load("res://tests/levels/%s.tscn" % _opts["level"])
	if packed == null:
		_fail("no level '%s'" % _opts["level"])
		return
	var level = packed.instance()
	root.add_child(level)
	var target = level.get_node("Target")
	_frames = int(round(float(_opts["seconds"]) * Engine.iterations_per_second))
	if _opts["camera"] == "cinetrack_close":
		var f = File.new()
		if f.open("res://tests/close_viewpoints.json", File.READ) != OK:
			_fail("cannot read tests/close_viewpoints.json")
			return
		_opts["config"] = f.get_as_text()
		f.close()
	match _opts["camera"]:
		"cinetrack", "cinetrack_close":
			_camera = Camera.new()
			_camera.set_script(load("res://addons/cinetrack/cinetrack_camera.gdns"))
			level.add_child(_camera)
			_camera.target = _camera.get_path_to(target)
			_camera.config_json = _opts["config"]
		"spring_arm":
			var pivot = _pivot(level, target)
			var arm = SpringArm.new()
			arm.spring_length = 4.0
			arm.add_excluded_object(target.get_rid())
			pivot.add_child(arm)
			_camera = Camera.new()
			arm.add_child(_camera)
		"clipped":
			var pivot = _pivot(level, target)
			_camera = ClippedCamera.new()
			_camera.transform = Transform(Basis(), Vector3(0, 0, 4))
			_camera.add_exception(target)
			pivot.add_child(_camera)
		_:
			_fail("unknown camera '%s'" % _opts["camera"])
			return
	_camera.current = true
	if _opts.has("frames"):
		_dress_for_rendering(level, target)
	_probe = Node.new()
	_probe.set_script(load("res://tests/probe.gd"))
	_probe.camera = _camera
	_probe.target = target
	_probe.offset = OFFSET
	_probe.radius = RADIUS
	level.add_child(_probe)


# What a rendered frame needs and a headless run does not: light, ambient, a visible target.
func _dress_for_rendering(level, target):
	var sun = DirectionalLight.new()
	sun.transform = Transform(Basis(Vector3(1, 0, 0), -1.0).rotated(Vector3.UP, 0.6), Vector3(0, 10, 0))
	sun.light_energy = 0.55
	level.add_child(sun)
	var env = Environment.new()
	env.background_mode = Environment.BG_COLOR
	env.background_color = Color(0.55, 0.65, 0.8)
	env.ambient_light_color = Color(0.6, 0.6, 0.65)
	env.ambient_light_energy = 0.6
	var world_env = WorldEnvironment.new()
	world_env.environment = env
	level.add_child(world_env)
	var body = MeshInstance.new()
	var capsule = CapsuleMesh.new()
	capsule.radius = 0.35
	capsule.mid_height = 1.1
	body.mesh = capsule
	var red = SpatialMaterial.new()
	red.albedo_color = Color(0.85, 0.15, 0.1)
	body.material_override = red
	body.transform = Transform(Basis(Vector3(1, 0, 0), PI / 2), Vector3(0, 0.9, 0))
	target.add_child(body)


func _capture():
	var every = int(_opts.get("every", "30"))
	var frame = _probe.rows.size() - 1
	if frame < 0 or frame % every != 0:
		return ""
	var image = root.get_texture().get_data()
	image.flip_y()
	var path = "%s/frame_%05d.png" % [_opts["frames"], frame]
	return "" if image.save_png(path) == OK else "cannot write " + path


func _pivot(level, target):
	var pivot = Spatial.new()
	pivot.set_script(load("res://tests/pivot.gd"))
	pivot.target = target
	pivot.offset = OFFSET
	level.add_child(pivot)
	return pivot


func _fail(message):
	printerr("run.gd: " + message)
	quit(1)


# Called at the start of each physics frame, before the nodes: the run ends the frame
# after the probe wrote its last row.
func _iteration(_delta):
	if _probe != null and _opts.has("frames"):
		var cerr = _capture()
		if cerr != "":
			_fail(cerr)
			return true
	if _probe == null or _probe.rows.size() < _frames:
		return false
	var err = _probe.error
	if err == "":
		err = _probe.write_csv(_opts["csv"])
	if err == "" and _opts.has("triangles"):
		err = _write_triangles(_opts["triangles"])
	if err != "":
		_fail(err)
		return true
	var mode = ""
	if _camera.has_method("get_stats"):
		var s = _camera.get_stats()
		mode = " plans=%d dropped=%d async_waits=%d cuts=%d mean_update_ms=%.3f static_triangles=%d bodies=%d" % [
				s["plans"], s["dropped_plans"], s["async_waits"],
				s["teleport_cuts"] + s["long_frame_cuts"] + s["lost_camera_cuts"], s["mean_update_ms"],
				s["static_triangles"], s["bodies"]]
	var vis = 0.0
	for r in _probe.rows:
		vis += float(r.split(",")[8])
	print("run.gd: %s/%s %d frames, mean visibility %.3f%s" % [_opts["level"], _opts["camera"],
			_probe.rows.size(), vis / _probe.rows.size(), mode])
	quit(0)
	return true


func _write_triangles(path):
	var reader = load("res://addons/cinetrack/scene_reader.gd").new()
	var tris = reader.read_static(_camera)
	var f = File.new()
	if f.open(path, File.WRITE) != OK:
		return "cannot write " + path
	for i in range(0, tris.size(), 3):
		var a = tris[i]
		var b = tris[i + 1]
		var c = tris[i + 2]
		f.store_line("%.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f" % [a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z])
	f.close()
	return ""
