# SPDX-License-Identifier: MIT
"""Context and Scene through the Python binding: edits, rays, errors, lifetimes, logging."""
import array
import unittest

import cinetrack
from cinetrack import CinetrackError, RayClass, Status
import scenario


class SceneTest(unittest.TestCase):
    def setUp(self):
        self.messages = []
        self.context = cinetrack.Context("embree", worker_threads=2,
                                         log=lambda level, message: self.messages.append((level, message)))
        self.scene = self.context.create_scene()
        self.box = self.scene.add_mesh(scenario.BOX_VERTICES, scenario.BOX_TRIANGLES)

    def tearDown(self):
        self.scene.close()
        self.context.close()

    def classify_one(self, origin, target):
        return self.scene.classify_rays([origin], [target])[0]

    def test_backend_and_log(self):
        self.assertEqual(self.context.backend, cinetrack.BackendKind.EMBREE)
        self.assertTrue(any(level == cinetrack.LogLevel.INFO and "Embree" in message
                            for level, message in self.messages), self.messages)

    def test_instances_move_and_go(self):
        self.assertNotEqual(self.box, 0)
        instance = self.scene.add_instance(self.box, scenario.box_transform(-1, -1, -6, 1, 1, -4), dynamic=True)
        self.scene.commit()
        self.assertEqual(self.classify_one((0, 0, 0), (0, 0, -10)), RayClass.OCCLUDED)
        self.assertEqual(self.classify_one((0, 0, -5), (0, 0, -10)), RayClass.COLLIDED)
        self.assertEqual(self.classify_one((5, 0, 0), (5, 0, -10)), RayClass.VISIBLE)
        self.scene.set_transform(instance, scenario.box_transform(4, -1, -6, 6, 1, -4))
        # Not visible to rays before the commit.
        self.assertEqual(self.classify_one((0, 0, 0), (0, 0, -10)), RayClass.OCCLUDED)
        self.scene.commit()
        self.assertEqual(self.classify_one((0, 0, 0), (0, 0, -10)), RayClass.VISIBLE)
        self.assertEqual(self.classify_one((5, 0, 0), (5, 0, -10)), RayClass.OCCLUDED)
        self.scene.remove_instance(instance)
        self.scene.commit()
        self.assertEqual(self.classify_one((5, 0, 0), (5, 0, -10)), RayClass.VISIBLE)
        with self.assertRaises(CinetrackError) as caught:
            self.scene.remove_instance(instance)
        self.assertEqual(caught.exception.status, Status.ERROR_NOT_FOUND)
        self.scene.remove_mesh(self.box)

    def test_instance_velocity(self):
        moving = self.scene.add_instance(self.box, scenario.box_transform(-1, -1, -6, 1, 1, -4), dynamic=True)
        still = self.scene.add_instance(self.box, scenario.box_transform(4, -1, -6, 6, 1, -4))
        self.scene.set_instance_velocity(moving, (3, 0, 0))
        self.scene.set_instance_velocity(moving, [0, 0, 1], angular=(0, 0.5, 0))
        self.scene.commit()
        # The committed scene is the one without motion.
        self.assertEqual(self.classify_one((0, 0, 0), (0, 0, -10)), RayClass.OCCLUDED)
        with self.assertRaises(CinetrackError) as caught:
            self.scene.set_instance_velocity(still, (1, 0, 0))
        self.assertEqual(caught.exception.status, Status.ERROR_INVALID_STATE)
        with self.assertRaises(CinetrackError) as caught:
            self.scene.set_instance_velocity(moving, (float("nan"), 0, 0))
        self.assertIn("linear_velocity", caught.exception.message)
        with self.assertRaises(ValueError):
            self.scene.set_instance_velocity(moving, (1, 0))

    def test_not_occluder_flag(self):
        self.scene.add_instance(self.box, scenario.box_transform(-1, -1, -6, 1, 1, -4), not_occluder=True)
        self.scene.commit()
        self.assertEqual(self.classify_one((0, 0, 0), (0, 0, -10)), RayClass.VISIBLE)

    def test_inputs_in_several_shapes(self):
        flat = [c for v in scenario.BOX_VERTICES for c in v]
        mesh_a = self.scene.add_mesh(flat, scenario.BOX_TRIANGLES)
        mesh_b = self.scene.add_mesh(array.array("f", flat), array.array("I", scenario.BOX_TRIANGLES))
        triples = [tuple(scenario.BOX_TRIANGLES[i:i + 3]) for i in range(0, 36, 3)]
        mesh_c = self.scene.add_mesh(scenario.BOX_VERTICES, triples)
        self.assertEqual(len({self.box, mesh_a, mesh_b, mesh_c}), 4)
        self.scene.add_instance(mesh_b)  # identity
        self.scene.commit()
        classes = self.scene.classify_rays([0, 0, 5, 5, 5, 5], [0, 0, -5, 5, 5, -5])
        self.assertEqual(classes, [RayClass.OCCLUDED, RayClass.VISIBLE])
        # Buffers: 1-D float32, and a 2-D (n, 3) view of one, as numpy arrays would be.
        origins = array.array("f", [0, 0, 5, 5, 5, 5])
        targets2d = memoryview(array.array("f", [0, 0, -5, 5, 5, -5])).cast("B").cast("f", shape=[2, 3])
        raw = self.scene.classify_rays(origins, targets2d, as_bytes=True)
        self.assertEqual(raw, bytes([RayClass.OCCLUDED, RayClass.VISIBLE]))
        # A float64 buffer is not float32: it goes the slow way, with the same result.
        self.assertEqual(self.scene.classify_rays(array.array("d", origins), array.array("d", [0, 0, -5, 5, 5, -5])),
                         [RayClass.OCCLUDED, RayClass.VISIBLE])

    def test_bad_input_names_the_argument(self):
        cases = [
            (lambda: self.scene.add_mesh(scenario.BOX_VERTICES, [0, 1, 8]), "indices"),
            (lambda: self.scene.add_mesh([(0, 0, 0), (1, 0, 0), (0, float("nan"), 0)], [0, 1, 2]), "xyz"),
            (lambda: self.scene.add_instance(self.box, [0.0] * 16), "transform"),
            (lambda: self.scene.add_instance(self.box, (1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0,
                                                        float("inf"), 0, 0, 1)), "transform"),
            (lambda: self.scene.add_instance(12345), "mesh_id"),
            (lambda: self.scene.set_transform(777, None), "instance_id"),
            (lambda: self.scene.classify_rays([], []), "count"),
        ]
        for call, argument in cases:
            with self.assertRaises(CinetrackError) as caught:
                call()
            self.assertIn(argument, caught.exception.message)
        # ...and the scene is as it was.
        self.scene.add_instance(self.box, scenario.box_transform(-1, -1, -6, 1, 1, -4))
        self.scene.commit()
        self.assertEqual(self.classify_one((0, 0, 0), (0, 0, -10)), RayClass.OCCLUDED)

    def test_binding_side_shape_errors(self):
        with self.assertRaises(ValueError):
            self.scene.add_mesh([0, 0, 0, 1], [0, 1, 2])
        with self.assertRaises(ValueError):
            self.scene.add_instance(self.box, [1, 0, 0])
        with self.assertRaises(ValueError):
            self.scene.classify_rays([(0, 0, 0)], [(0, 0, 1), (0, 0, 2)])
        with self.assertRaises(TypeError):
            self.scene.add_mesh("not numbers", [0, 1, 2])
        with self.assertRaises(ValueError):
            cinetrack.Context("warp_drive")

    def test_mesh_in_use_cannot_go(self):
        self.scene.add_instance(self.box)
        with self.assertRaises(CinetrackError) as caught:
            self.scene.remove_mesh(self.box)
        self.assertEqual(caught.exception.status, Status.ERROR_INVALID_STATE)

    def test_raw_abi_raises_too(self):
        with self.assertRaises(CinetrackError) as caught:
            cinetrack.lib.ct_scene_commit(None)
        self.assertIn("scene", caught.exception.message)
        self.assertEqual(cinetrack.lib.ct_last_error_message().decode(), caught.exception.message)
        with self.assertRaises(Exception):  # ctypes refuses a context where a scene belongs
            cinetrack.lib.ct_scene_commit(self.context.handle)


class LifetimeTest(unittest.TestCase):
    def test_with_blocks_destroy_the_handles(self):
        with cinetrack.Context("embree") as context:
            with context.create_scene() as scene:
                scenario.build_scene(scene)
                with scene.tracker(scenario.CONFIG) as tracker:
                    tracker.update(scenario.DT, cinetrack.TargetState())
                self.assertTrue(tracker.closed)
                with self.assertRaises(ValueError):
                    tracker.update(scenario.DT, cinetrack.TargetState())
            self.assertTrue(scene.closed)
        self.assertTrue(context.closed)
        context.close()  # twice is fine

    def test_context_closed_before_its_scene_reports_it(self):
        messages = []
        context = cinetrack.Context("embree", log=lambda level, message: messages.append((level, message)))
        scene = context.create_scene()
        scenario.build_scene(scene)
        context.close()
        self.assertTrue(any(level == cinetrack.LogLevel.WARNING and "1 scene" in message
                            for level, message in messages), messages)
        # The scene keeps working, and the log callback is still alive for it.
        with scene.tracker(scenario.CONFIG) as tracker:
            pose = tracker.update(scenario.DT, cinetrack.TargetState())
            self.assertEqual(len(tuple(pose.position)), 3)
        scene.close()

    def test_tracker_keeps_its_scene_alive(self):
        context = cinetrack.Context("embree")
        scene = context.create_scene()
        scenario.build_scene(scene)
        tracker = cinetrack.Tracker(scene, scenario.CONFIG)
        scene.close()
        context.close()
        for frame in range(1, 31):
            tracker.update(scenario.DT, cinetrack.TargetState(position=(0, 0, -0.025 * frame),
                                                              velocity=(0, 0, -1.5)))
        self.assertGreater(tracker.stats().plans, 0)
        tracker.close()


if __name__ == "__main__":
    unittest.main()
