# A crate sliding to and fro across the target's way: its origin follows
# start + axis * amplitude * sin(2 pi (t / period + phase)), set as a transform each
# physics frame (no velocity of its own: the glue derives it from the motion).
extends KinematicBody

export var axis = Vector3(1, 0, 0)
export var amplitude = 2.0
export var period = 5.0
export var phase = 0.0

var _start = Vector3()
var _time = 0.0


func _ready():
	process_priority = -10
	_start = global_transform.origin


func _physics_process(delta):
	_time += delta
	var xf = global_transform
	xf.origin = _start + axis.normalized() * amplitude * sin(TAU * (_time / period + phase))
	global_transform = xf
