# The target: a KinematicBody walking its waypoints (x and z; y is left to gravity and
# the floor) over and over by move_and_slide, turning to face where it goes (-Z forward).
# It moves before every camera in the physics frame (process_priority -10).
extends KinematicBody

export(PoolVector3Array) var waypoints = PoolVector3Array()
export var speed = 2.0
export var turn_rate = 6.0  # 1/s, how fast the heading follows the path

var _next = 0
var _vertical = 0.0


func _ready():
	process_priority = -10


func _physics_process(delta):
	if waypoints.size() == 0:
		return
	var to = waypoints[_next] - global_transform.origin
	to.y = 0.0
	if to.length() < 0.3:
		_next = (_next + 1) % waypoints.size()
		to = waypoints[_next] - global_transform.origin
		to.y = 0.0
	var v = to.normalized() * speed
	var heading = atan2(-v.x, -v.z)
	rotation.y = lerp_angle(rotation.y, heading, min(1.0, turn_rate * delta))
	_vertical -= 9.8 * delta
	var moved = move_and_slide(Vector3(v.x, _vertical, v.z), Vector3.UP, true)
	_vertical = moved.y if not is_on_floor() else 0.0
