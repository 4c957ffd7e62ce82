# The pivot of the engine cameras' third-person rigs: each physics frame it sits at the
# target sphere's centre, turned with the target's heading, so that its +Z points behind
# the target (SpringArm casts along its +Z; ClippedCamera sits 4 m along it).
extends Spatial

var target = null
var offset = Vector3(0, 1.2, 0)


func _ready():
	process_priority = -5


func _physics_process(_delta):
	var t = target.global_transform
	global_transform = Transform(Basis(Vector3.UP, t.basis.get_euler().y), t.origin + offset)
