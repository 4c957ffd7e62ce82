# SPDX-License-Identifier: MIT
"""The scenario of tests/client/c_tracker_host.c through the Python binding, plus bad input."""
import ctypes
import math
import unittest

import cinetrack
from cinetrack import CinetrackError, Status
import scenario


def walking_target(t):
    return cinetrack.TargetState(position=(0.0, 0.0, -scenario.SPEED * t),
                                 velocity=(0.0, 0.0, -scenario.SPEED),
                                 desired_velocity=(0.0, 0.0, -scenario.SPEED))


class TrackingTest(unittest.TestCase):
    def setUp(self):
        self.context = cinetrack.Context(cinetrack.BackendKind.EMBREE)
        self.scene = self.context.create_scene()
        scenario.build_scene(self.scene)
        self.tracker = cinetrack.Tracker(self.scene, scenario.CONFIG)

    def tearDown(self):
        self.tracker.close()
        self.scene.close()
        self.context.close()

    def test_keeps_the_walking_target_in_view(self):
        visibility_sum, frames = 0.0, 0
        pose = cinetrack.CameraPose()
        for frame in range(1, scenario.FRAMES + 1):
            t = frame * scenario.DT
            target = walking_target(t)
            self.tracker.update(scenario.DT, target, out=pose)
            self.assertTrue(all(math.isfinite(v) for v in pose.position), "frame %d: %r" % (frame, pose))
            norm = math.sqrt(sum(q * q for q in pose.orientation))
            self.assertAlmostEqual(norm, 1.0, places=6)
            centre = (target.position[0], target.position[1] + 1.2, target.position[2])
            visibility = scenario.probe(self.scene, pose.position, centre)
            self.assertGreaterEqual(visibility, 0.0)
            # The target stays in view: no frame starts a new shot.
            self.assertEqual((pose.cut, pose.cut_reason), (0, cinetrack.CutReason.NONE), "frame %d" % frame)
            if t >= 2.0:
                visibility_sum += visibility
                frames += 1
        stats = self.tracker.stats()
        info, polyline = self.tracker.plan()
        mean = visibility_sum / frames
        print("\nplans %d, last plan %.1f ms, mean visibility from 2 s on %.3f, plan polyline %d points"
              % (stats.plans, stats.last_plan_ms, mean, info.point_count))
        self.assertGreaterEqual(stats.plans, 30)
        self.assertEqual(stats.editor_cuts, 0)
        self.assertEqual(stats.backend, cinetrack.BackendKind.EMBREE)
        self.assertEqual(stats.predictor, cinetrack.PredictorKind.CONSTANT_VELOCITY)
        self.assertAlmostEqual(stats.time, scenario.FRAMES * scenario.DT, places=6)
        # The view guard's fields, appended last: a state of the three, and no jump
        # without the move that started its way.
        self.assertIn(stats.view_guard_state, (0, 1, 2, 3))
        self.assertLessEqual(stats.view_guard_jumps, stats.view_guard_moves)
        self.assertTrue(info.has_plan)
        self.assertEqual(len(polyline), info.point_count)
        self.assertTrue(all(len(p) == 3 and all(math.isfinite(c) for c in p) for p in polyline))
        self.assertGreaterEqual(mean, 0.9, "the camera did not keep the target in view")

    def test_debug_draw_after_a_plan(self):
        config = {"threads": {"async": False}, "tracks": {"count": 300, "steps": 40},
                  "prediction": {"predictor": "constant_velocity"},
                  "target": {"radius_m": 0.5, "offset_m": [0, 1.5, 0]},
                  "costs": {"distance_range_m": [2.5, 7]},
                  "goal": {"viewpoints": [{"distance": d, "elevation_deg": e, "azimuth_deg": a}
                                          for d, e, a in ((5, 20, 0), (5, 20, 40), (4, 10, -40))]}}
        with cinetrack.Tracker(self.scene, config) as tracker:
            empty = tracker.debug()
            self.assertFalse(empty["has_plan"])
            self.assertEqual((empty["tracks"], empty["sight_rays"], empty["goal_viewpoint"]), ([], [], -1))
            for frame in range(1, 31):
                tracker.update(scenario.DT, walking_target(frame * scenario.DT))
            d = tracker.debug()
            self.assertTrue(d["has_plan"])
            self.assertEqual(len(d["viewpoints"]), 3)
            self.assertIn(d["goal_viewpoint"], (0, 1, 2))
            self.assertLess(math.dist(d["goal_position"], d["viewpoints"][d["goal_viewpoint"]]), 1e-9)
            self.assertEqual(len(d["tracks"]), cinetrack.DEBUG_BEST_TRACKS)
            costs = [cost for cost, _ in d["tracks"]]
            self.assertEqual(costs, sorted(costs))
            self.assertTrue(all(len(points) == 41 for _, points in d["tracks"]))
            info, played = tracker.plan()
            self.assertAlmostEqual(costs[0], info.cost, places=12)
            self.assertLess(max(math.dist(a, b) for a, b in zip(d["tracks"][0][1], played)), 1e-9)
            # The sphere as configured: the target's position plus (0, 1.5, 0), radius 0.5.
            target = walking_target(30 * scenario.DT).position
            self.assertLess(math.dist(d["target_centre"], (target[0], target[1] + 1.5, target[2])), 1e-12)
            self.assertEqual(d["target_radius"], 0.5)
            self.assertEqual(d["distance_range"], (2.5, 7.0))
            self.assertEqual(len(d["sight_rays"]), 6)
            for origin, end, ray_class in d["sight_rays"]:
                self.assertAlmostEqual(math.dist(end, d["target_centre"]), 0.5, places=9)
                self.assertIsInstance(ray_class, cinetrack.RayClass)
            if not d["view_guard_active"]:
                self.assertEqual(d["view_guard_offset"], (0.0, 0.0, 0.0))

    def test_debug_draw_refuses_a_short_buffer(self):
        for frame in range(1, 4):
            self.tracker.update(scenario.DT, walking_target(frame * scenario.DT))
        d = cinetrack.DebugDraw()
        cinetrack.lib.ct_tracker_get_debug(self.tracker.handle, d)
        points = (ctypes.c_double * 3)(7.0, 7.0, 7.0)
        d.track_points, d.track_point_capacity = points, 1
        with self.assertRaises(CinetrackError) as caught:
            cinetrack.lib.ct_tracker_get_debug(self.tracker.handle, d)
        self.assertEqual(caught.exception.status, Status.ERROR_INVALID_ARGUMENT)
        self.assertIn("track_point_capacity", str(caught.exception))
        self.assertEqual(tuple(points), (7.0, 7.0, 7.0))

    def test_same_inputs_same_poses(self):
        # async off: deterministic. A second tracker on the same scene replays the same poses.
        with cinetrack.Tracker(self.scene, scenario.CONFIG) as other:
            for frame in range(1, 121):
                target = walking_target(frame * scenario.DT)
                a = self.tracker.update(scenario.DT, target)
                b = other.update(scenario.DT, target)
                self.assertEqual(tuple(a.position), tuple(b.position))
                self.assertEqual(tuple(a.orientation), tuple(b.orientation))

    def test_nan_position_raises_naming_the_argument(self):
        self.tracker.update(scenario.DT, walking_target(scenario.DT))
        bad = walking_target(2 * scenario.DT)
        bad.position = (0.0, float("nan"), 0.0)
        with self.assertRaises(CinetrackError) as caught:
            self.tracker.update(scenario.DT, bad)
        error = caught.exception
        self.assertEqual(error.status, Status.ERROR_INVALID_ARGUMENT)
        self.assertEqual(error.status_name, "CT_ERROR_INVALID_ARGUMENT")
        self.assertEqual(error.function, "ct_tracker_update")
        self.assertIn("position", error.message)
        self.assertIn("position", str(error))
        # The failed call left the tracker as it was: it goes on tracking.
        before = self.tracker.stats().time
        pose = self.tracker.update(scenario.DT, walking_target(2 * scenario.DT))
        self.assertTrue(all(math.isfinite(v) for v in pose.position))
        self.assertAlmostEqual(self.tracker.stats().time, before + scenario.DT, places=9)

    def test_other_bad_target_fields(self):
        for field, value in (("velocity", (float("inf"), 0, 0)), ("desired_velocity", (0, float("nan"), 0)),
                             ("yaw_rate", float("nan"))):
            bad = walking_target(0.0)
            setattr(bad, field, value)
            with self.assertRaises(CinetrackError) as caught:
                self.tracker.update(scenario.DT, bad)
            self.assertIn(field, caught.exception.message)
        for dt in (-1.0, float("nan"), 61.0):
            with self.assertRaises(CinetrackError) as caught:
                self.tracker.update(dt, walking_target(0.0))
            self.assertIn("dt", caught.exception.message)
        small = walking_target(0.0)
        small.struct_size = 4
        with self.assertRaises(CinetrackError) as caught:
            self.tracker.update(scenario.DT, small)
        self.assertIn("struct_size", caught.exception.message)
        self.tracker.update(scenario.DT, walking_target(scenario.DT))

    def test_unknown_config_key_raises_naming_the_key(self):
        with self.assertRaises(CinetrackError) as caught:
            cinetrack.Tracker(self.scene, {"threads": {"async": False}, "trakcs": 800})
        self.assertEqual(caught.exception.status, Status.ERROR_INVALID_ARGUMENT)
        self.assertIn("trakcs", caught.exception.message)
        with self.assertRaises(CinetrackError) as caught:
            cinetrack.Tracker(self.scene, '{"threads": {"async": false}, "tracks": ')
        self.assertEqual(caught.exception.status, Status.ERROR_INVALID_ARGUMENT)
        with self.assertRaises(CinetrackError) as caught:
            cinetrack.Tracker(self.scene, {"prediction": {"predictor": "psychic"}})
        self.assertIn("predictor", caught.exception.message)
        # The scene and the existing tracker are untouched.
        pose = self.tracker.update(scenario.DT, walking_target(scenario.DT))
        self.assertTrue(all(math.isfinite(v) for v in pose.position))

    def test_viewpoints_prediction_predictor_reset(self):
        self.tracker.set_viewpoints([(4.0, 15.0, 0.0), (5.0, 20.0, 45.0)])
        with self.assertRaises(CinetrackError) as caught:
            self.tracker.set_viewpoints([(-1.0, 15.0, 0.0)])
        self.assertIn("distance", caught.exception.message)
        with self.assertRaises(CinetrackError) as caught:
            self.tracker.set_viewpoints([(4.0, 15.0, 0.0)] * (cinetrack.MAX_VIEWPOINTS + 1))
        self.assertIn("count", caught.exception.message)
        self.tracker.set_predictor("host")
        self.tracker.set_prediction([(0.0, 0.0, -scenario.SPEED * 0.1 * i) for i in range(40)], 0.1)
        with self.assertRaises(CinetrackError):
            self.tracker.set_prediction([(0.0, 0.0, 0.0)], 0.0)
        with self.assertRaises(ValueError):
            self.tracker.set_predictor("psychic")
        for frame in range(1, 31):
            self.tracker.update(scenario.DT, walking_target(frame * scenario.DT))
        self.assertEqual(self.tracker.stats().predictor, cinetrack.PredictorKind.HOST)
        self.tracker.set_predictor(cinetrack.PredictorKind.CONSTANT_VELOCITY)
        self.tracker.reset(walking_target(0.0), camera_position=(0.0, 2.0, 5.0))
        self.assertEqual(self.tracker.stats().time, 0.0)
        with self.assertRaises(CinetrackError) as caught:
            self.tracker.reset(walking_target(0.0), camera_position=(0.0, float("nan"), 5.0))
        self.assertIn("camera_position", caught.exception.message)
        self.tracker.reset(walking_target(0.0))
        pose = self.tracker.update(scenario.DT, walking_target(scenario.DT))
        self.assertTrue(all(math.isfinite(v) for v in pose.position))
        info, _ = self.tracker.plan()
        self.assertTrue(info.has_plan)

    def test_config_reads_back_the_effective_settings(self):
        config = self.tracker.config()
        self.assertEqual(config["tracks"]["horizon_s"], 5.0)
        self.tracker.set_viewpoints([(6.5, 15.0, 30.0)])
        self.assertEqual(self.tracker.config()["goal"]["viewpoints"],
                         [{"distance": 6.5, "elevation_deg": 15.0, "azimuth_deg": 30.0}])
        copy = cinetrack.Tracker(self.scene, self.tracker.config())
        self.assertEqual(copy.config(), self.tracker.config())

    def test_set_config_changes_run_time_keys_and_refuses_creation_keys(self):
        self.tracker.set_config({"schedule": {"interval_s": 0.5}, "costs": {"weights": {"occlusion": 0.3}}})
        config = self.tracker.config()
        self.assertEqual(config["schedule"]["interval_s"], 0.5)
        self.assertEqual(config["costs"]["weights"]["occlusion"], 0.3)
        with self.assertRaises(CinetrackError) as caught:
            self.tracker.set_config({"schedule": {"interval_s": 1.0}, "tracks": {"count": 17}})
        self.assertEqual(caught.exception.status, Status.ERROR_INVALID_STATE)
        self.assertIn("tracks", caught.exception.message)
        with self.assertRaises(CinetrackError) as caught:
            self.tracker.set_config('{"schedule": {"progress": 7}}')
        self.assertEqual(caught.exception.status, Status.ERROR_INVALID_ARGUMENT)
        self.assertIn("schedule.progress", caught.exception.message)
        self.assertEqual(self.tracker.config(), config)
        self.tracker.set_config(config)  # creation keys at their values pass

    def test_framing_shows_the_target_where_asked(self):
        """The pose's orientation, applied by hand: the look-at point projects to the
        configured screen position for the given field of view and aspect."""
        fov, aspect, wanted = 60.0, 16.0 / 9.0, (0.3, -0.2)
        config = {"threads": {"async": False}, "tracks": {"count": 300, "steps": 40},
                  "framing": {"screen_x": wanted[0], "screen_y": wanted[1],
                              "vertical_fov_deg": fov, "aspect": aspect}}
        tan_y = math.tan(math.radians(fov) / 2)

        def screen_of(pose, point):
            x, y, z, w = pose.orientation
            v = [point[i] - pose.position[i] for i in range(3)]
            # The inverse rotation (conjugate quaternion) takes world into camera space.
            qx, qy, qz = -x, -y, -z
            tx = 2 * (qy * v[2] - qz * v[1])
            ty = 2 * (qz * v[0] - qx * v[2])
            tz = 2 * (qx * v[1] - qy * v[0])
            local = (v[0] + w * tx + (qy * tz - qz * ty),
                     v[1] + w * ty + (qz * tx - qx * tz),
                     v[2] + w * tz + (qx * ty - qy * tx))
            self.assertLess(local[2], 0, "the point is in front of the camera")
            return (local[0] / (-local[2] * tan_y * aspect), local[1] / (-local[2] * tan_y))

        with cinetrack.Tracker(self.scene, config) as tracker:
            pose = cinetrack.CameraPose()
            for frame in range(1, 61):
                tracker.update(scenario.DT, walking_target(frame * scenario.DT), out=pose)
                sx, sy = screen_of(pose, pose.look_at)
                self.assertAlmostEqual(sx, wanted[0], places=9, msg="frame %d" % frame)
                self.assertAlmostEqual(sy, wanted[1], places=9, msg="frame %d" % frame)
                right_y = 2 * (pose.orientation[0] * pose.orientation[1]
                               + pose.orientation[3] * pose.orientation[2])
                self.assertAlmostEqual(right_y, 0.0, places=9, msg="zero roll")
            # A dead zone as wide as the screen: the camera stops turning with the target.
            tracker.set_config({"framing": {"dead_zone_width": 2.0, "dead_zone_height": 2.0}})
            tracker.update(scenario.DT, walking_target(61 * scenario.DT), out=pose)
            held = tuple(pose.orientation)
            tracker.update(scenario.DT, walking_target(62 * scenario.DT), out=pose)
            self.assertEqual(tuple(pose.orientation), held)

    def test_look_input_turns_the_camera_in_the_same_frame(self):
        """A stick at 2 rad/s turns the view right by 2/60 rad in the first frame (the
        camera's azimuth about the target falls by that much); bad input names its field
        and leaves the tracker as it was."""
        config = {"threads": {"async": False}, "tracks": {"count": 300, "steps": 40},
                  "prediction": {"predictor": "constant_velocity"}}
        still = cinetrack.TargetState()

        def azimuth(pose):
            return math.atan2(pose.position[0], pose.position[2])

        with cinetrack.Tracker(self.scene, config) as tracker:
            pose = cinetrack.CameraPose()
            for _ in range(60):
                tracker.update(scenario.DT, still, out=pose)
            for field, kwargs in (("yaw", {"yaw": float("nan")}), ("zoom", {"zoom": float("inf")})):
                with self.assertRaises(CinetrackError) as caught:
                    tracker.set_look_input(**kwargs)
                self.assertEqual(caught.exception.status, Status.ERROR_INVALID_ARGUMENT)
                self.assertIn("look_input." + field, caught.exception.message)
            with self.assertRaises(ValueError):
                tracker.set_look_input(yaw=1.0, mode="joystick")
            before = azimuth(pose)
            tracker.set_look_input(yaw=2.0, mode="rate")
            tracker.update(scenario.DT, still, out=pose)
            turned = before - azimuth(pose)
            self.assertAlmostEqual(turned, 2.0 * scenario.DT, delta=0.5 * 2.0 * scenario.DT)
            stats = tracker.stats()
            self.assertEqual(stats.look_state, cinetrack.LookState.STEERING)
            self.assertGreater(stats.look_offset_deg, 0.0)
            tracker.set_look_input(mode=cinetrack.LookMode.RATE)
            tracker.set_look_input(pitch=0.1, mode="delta")
            tracker.update(scenario.DT, still, out=pose)
            self.assertEqual(tracker.stats().look_state, cinetrack.LookState.STEERING)

    def test_plan_before_any_update(self):
        info, points = self.tracker.plan()
        self.assertFalse(info.has_plan)
        self.assertEqual(points, [])

    def test_target_from_dict_and_bad_type(self):
        pose = self.tracker.update(scenario.DT, {"position": (0, 0, 0), "velocity": (0, 0, -1.5)})
        self.assertTrue(all(math.isfinite(v) for v in pose.position))
        with self.assertRaises(TypeError):
            self.tracker.update(scenario.DT, (0, 0, 0))
        with self.assertRaises(TypeError):
            cinetrack.TargetState(positon=(0, 0, 0))


if __name__ == "__main__":
    unittest.main()
