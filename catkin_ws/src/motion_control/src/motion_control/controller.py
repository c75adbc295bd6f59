"""The joint data controller: every control cycle, for every arm, the joint targets to send.

Per cycle: read the arms' states (every robot's answers through one set of links,
robot_links); for an arm on a linear move, the interpolator's pose at
`now` and a few damped-least-squares steps from the commanded joints toward it (all arms in
one batch); for a joint move, the interpolated joints; send every arm its targets, moving or
not (the robot's watchdog wants a command every cycle, also while idle).

The commanded joints are the integration state: the measured ones are one frame behind, and
integrating from them would feed the lag back into the path. The measured joints are checked
against the command they answer instead (the state says which command it applied).

No ROS here: time is given by the caller, so the same code runs on sim time, wall time or in
a test.
"""
import threading

import numpy as np

from .interpolator import line_ends, line_poses_at
from .kinematics import DampedLeastSquares, pose_errors, tool_poses, track
from .robot_links import make_links
from .udp_robot import MODE_PROTECTIVE_STOP


class Motion:
    """A move handed to the controller, and how it ended. `done` is set when it has ended."""

    def __init__(self, move, target_pose=None):
        self.move = move
        self.target_pose = target_pose          # 4x4 in the base frame, for the result's errors
        self.t0 = None                          # the controller's time at its first cycle
        self.progress = 0.0
        self.tool = None                        # the commanded tool pose, for feedback (or None:
        self.q = None                           # then FK of q, the commanded joints)
        self.final_seq = None                   # first command that held the final target
        self.on_target = True                   # the last command put the tool on the path's pose
        self.cancelled = False
        self.success = None
        self.message = ""
        self.position_error = self.angle_error = float("nan")
        self.done = threading.Event()

    def finish(self, success, message):
        self.success, self.message = success, message
        self.done.set()


class Arm:
    """One robot as the controller sees it: its chain, its robot's UDP address and its commanded
    joints. The controller links it to the robot (`links`, `index`)."""

    def __init__(self, name, chain, address):
        self.name, self.chain = name, chain
        try:
            self.address = (str(address[0]), int(address[1]))  # (host, port) of the robot's UDP
        except (TypeError, ValueError, IndexError):
            raise ValueError("%s: the robot's address must be (host, port), got %r" % (name, address)) from None
        self.links, self.index = None, None
        self.q_cmd = None                       # None until we know where the arm is
        self.motion = None
        self.lag = 0.0                          # |measured - commanded| of the last answered command
        self.following_errors = 0               # answers further off than the follow tolerance
        self.tracking_misses = 0                # cycles whose DLS did not reach the path pose

    @property
    def state(self):
        """The robot's newest state (a udp_robot.RobotState), or None before it answered."""
        return self.links.state(self.index)

    @property
    def stopped(self):
        state = self.state
        return state is not None and state.mode == MODE_PROTECTIVE_STOP


class Busy(Exception):
    pass


class JointDataController:

    def __init__(self, arms, period, dls=None, track_tol=1e-4, path_tol=(2e-3, 2e-2), follow_tol=1e-2,
                 abort_lag=0.1, settle_tol=1e-3, settle_timeout=2.0, iterations=3, compiled=True, links=None):
        """compiled: the compiled kinematics and links (the default), or the Python reference of
        both. links: the robots' links, one per arm in order (robot_links.make_links); made from
        the arms' addresses when not given."""
        self.arms = {a.name: a for a in arms}
        self._arm_list = list(arms)
        self.links = links if links is not None else make_links(
            [(a.address[0], a.address[1], a.chain.n) for a in arms], compiled, names=[a.name for a in arms])
        if len(self.links) != len(arms):
            raise ValueError("%d links for %d arms" % (len(self.links), len(arms)))
        for k, arm in enumerate(arms):
            arm.links, arm.index = self.links, k
        self.period = period
        self.dls = dls or DampedLeastSquares()
        self.track_tol = track_tol              # per cycle, the command is this close to the path (m, rad)
        self.converge_tol = 1e-7                # DLS iterations stop early when every arm is this close
        self.arrive_tol = 1e-6                  # the final command is this close to the goal
        self.path_tol = path_tol                # (m, rad): further off the path than this aborts the move
        self.follow_tol = follow_tol            # rad: measured vs commanded, counted
        self.abort_lag = abort_lag              # rad: measured vs commanded, aborts the move
        self.settle_tol = settle_tol            # rad: measured vs final target for "arrived"
        self.settle_timeout = settle_timeout    # s after the end of the profile
        self.iterations = iterations
        self.compiled = compiled                # the compiled kinematics core, or the numpy reference
        self._lock = threading.Lock()
        self._last_now = None                   # the time the commanded joints were computed for
        self._ending = []                       # (arm, motion, measured joints, success, message)
        self._line_ends = {}                    # id(chain) -> (moves, their ends stacked)

    # --- called from other threads (action servers, subscribers) ------------------------------

    def seed(self, name, q):
        """Where the arm is, before it is commanded (from its joint_states: the UDP protocol only
        answers commands, and the first command must not move the arm)."""
        with self._lock:
            arm = self.arms[name]
            if arm.q_cmd is None:
                arm.q_cmd = np.array(q, dtype=float)

    def commanded(self, name):
        with self._lock:
            arm = self.arms[name]
            if arm.q_cmd is None:
                raise Busy("%s: no joint state yet (is the robot up?)" % name)
            if arm.stopped:
                raise Busy("%s is in a protective stop: call /%s/reset" % (name, name))
            if arm.motion is not None:
                raise Busy("%s is busy with another motion" % name)
            return arm.q_cmd.copy()

    def moving(self):
        """Whether any arm has a motion (queued, running or braking)."""
        with self._lock:
            return any(arm.motion is not None for arm in self.arms.values())

    def start(self, name, motion, q_start):
        """Queue a planned motion; the next cycle starts it. q_start is what it was planned from."""
        with self._lock:
            arm = self.arms[name]
            if arm.motion is not None:
                raise Busy("%s is busy with another motion" % name)
            if arm.stopped:
                raise Busy("%s is in a protective stop: call /%s/reset" % (name, name))
            if arm.q_cmd is None or np.max(np.abs(arm.q_cmd - q_start)) > 1e-9:
                raise Busy("%s moved since the motion was planned" % name)
            arm.motion = motion

    def cancel(self, motion):
        """Brake out of a motion at its acceleration limit; it ends (cancelled) once at rest."""
        with self._lock:
            if motion.done.is_set() or motion.cancelled:
                return
            motion.cancelled = True
            if motion.t0 is not None and self._last_now is not None:
                motion.move.brake(max(0.0, self._last_now - motion.t0))
            else:
                motion.move.brake(0.0)

    # --- the robots' state stream, for a cycle locked to it (stream_clock) ---------------------

    def fds(self):
        """The file descriptors the robots' states arrive on: what the stream clock waits on."""
        return self.links.fds()

    def receive(self, fd=None):
        """Read the states waiting (on `fd`, or everywhere); the next cycle takes them."""
        return self.links.receive(fd)

    def answered(self):
        """Whether every arm whose robot answers has applied the last command sent to it; None
        when no robot answers (the cycles then keep their own time)."""
        return self.links.answered()

    def close(self):
        self.links.close()

    # --- the control cycle --------------------------------------------------------------------

    def cycle(self, now, ahead=None):
        """One control cycle at `now`. ahead None: the commands for `now`, computed and sent (the
        reference order). ahead a time (s, the period when the cycles are locked to the robots'
        stream): the commands computed in the cycle before are sent at once, then those for
        now + ahead are computed for the next cycle, so that a cycle's commands go out as soon
        as it starts, the robots' answers just in, and reach their next frame however long the
        computing takes. The states read at the start still decide what is sent: an arm found
        in a protective stop holds where it stopped, an aborted move's arm holds its last target."""
        with self._lock:
            self._read_states()
            if ahead is None or self._last_now is None:
                self._compute(now)
            self._send()
            self._check_arrivals(now)
            if ahead is not None:
                self._compute(now + ahead)
            self._finish_ended()

    def _compute(self, now):
        """Every moving arm's next target (arm.q_cmd), for time `now`."""
        dt = self.period if self._last_now is None else max(now - self._last_now, 1e-6)
        self._last_now = now
        linear, joint = [], []
        for arm in self.arms.values():
            m = arm.motion
            if m is None or arm.q_cmd is None:
                continue
            if m.t0 is None:
                m.t0 = now
            (linear if m.move.kind == "linear" else joint).append(arm)
        for arm in joint:
            t = now - arm.motion.t0
            arm.q_cmd = arm.motion.move.joints(t)
            arm.motion.tool = None          # computed on demand: FK per arm per cycle costs
            arm.motion.q = arm.q_cmd
            arm.motion.progress = arm.motion.move.fraction(t)
        if linear:
            self._track_lines(linear, now, dt)

    def _send(self):
        """Every arm its commanded joints, moving or not (the robot's watchdog wants a command
        every cycle), as computed for the time `_last_now`."""
        now = self._last_now
        known = [arm for arm in self._arm_list if arm.q_cmd is not None]
        seqs = self.links.send([arm.index for arm in known], [arm.q_cmd for arm in known])
        for arm, seq in zip(known, seqs):
            m = arm.motion
            if m is not None and m.t0 is not None and m.final_seq is None and m.on_target \
                    and now - m.t0 >= m.move.duration:
                m.final_seq = seq           # the first command holding the final target

    def _read_states(self):
        for index, mode, clamped, lag, lag_joint in self.links.take():
            arm = self._arm_list[index]
            if arm.q_cmd is None:                # a robot that answers before joint_states came
                arm.q_cmd = np.array(arm.state.positions)
            if mode == MODE_PROTECTIVE_STOP:
                # hold where the arm stopped, so that after /reset the first command does not jump
                arm.q_cmd = np.array(arm.state.positions)
                self._abort(arm, "%s: protective stop (the robot stopped itself: watchdog or fault); "
                                 "call /%s/reset" % (arm.name, arm.name))
                continue
            if lag is None:                      # it answers a command older than the links remember
                continue
            arm.lag = lag
            if lag > self.follow_tol:
                arm.following_errors += 1
            if arm.motion is None:
                continue
            if clamped:
                self._abort(arm, "%s: the robot clamped a target at a joint limit" % arm.name)
            elif lag > self.abort_lag:
                self._abort(arm, "%s: the arm lags its targets by %.3f rad at joint %s"
                            % (arm.name, lag, arm.chain.names[lag_joint]))

    def _track_lines(self, arms, now, dt):
        """DLS from the commanded joints toward each line's pose at now: one batch per arm model."""
        groups = {}
        for arm in arms:
            groups.setdefault(id(arm.chain), []).append(arm)
        for group in groups.values():
            self._track_group(group[0].chain, group, now, dt)

    def _track_group(self, chain, arms, now, dt):
        moves = [a.motion.move for a in arms]
        u = [move.fraction(now - a.motion.t0) for move, a in zip(moves, arms)]
        target = line_poses_at(self._ends_of(chain, moves), u, self.compiled)
        q0 = np.array([a.q_cmd for a in arms])
        # never ask more than the joints' speed limit: the robot would clamp or lag
        q, tool, ep, er = track(chain, q0, target, self.dls, self.iterations, self.converge_tol,
                                chain.velocity * dt, self.compiled)
        ep, er = ep.tolist(), er.tolist()
        inside = chain.within_limits(q).tolist()
        for i, arm in enumerate(arms):
            m = arm.motion
            arm.q_cmd = q[i]
            m.tool, m.q = tool[i], q[i]
            m.progress = u[i]
            if ep[i] > self.track_tol or er[i] > self.track_tol:
                arm.tracking_misses += 1
            # past the end of the profile the target stands still: the move has arrived only
            # once the command is on it, to the precision the solver reaches
            m.on_target = ep[i] <= self.arrive_tol and er[i] <= self.arrive_tol
            if ep[i] > self.path_tol[0] or er[i] > self.path_tol[1]:
                self._abort(arm, "%s: cannot follow the line (%.4f m, %.4f rad off the path): a joint limit "
                                 "or singularity" % (arm.name, ep[i], er[i]))
            elif not inside[i]:
                arm.q_cmd = np.clip(q[i], chain.lower, chain.upper)
                self._abort(arm, "%s: the line leaves the joint limits" % arm.name)

    def _ends_of(self, chain, moves):
        """The group's lines' ends, stacked once while its moves stay the same (a move's ends
        never change, braking included): stacking a hundred each cycle cost a tenth of it."""
        kept = self._line_ends.get(id(chain))
        if kept is None or len(kept[0]) != len(moves) or any(a is not b for a, b in zip(kept[0], moves)):
            kept = self._line_ends[id(chain)] = (moves, line_ends(moves))
        return kept[1]

    def _check_arrivals(self, now):
        for arm in self.arms.values():
            m = arm.motion
            if m is None or m.t0 is None:
                continue
            state = arm.state if m.final_seq is not None else None
            if state is not None and state.command_seq >= m.final_seq:
                if max(abs(a - b) for a, b in zip(state.positions, arm.q_cmd)) <= self.settle_tol:
                    m.progress = 1.0
                    if m.cancelled:
                        self._end(arm, False, "%s: cancelled, stopped on the way" % arm.name)
                    else:
                        self._end(arm, True, lambda m, name=arm.name: "%s: arrived (%.2e m, %.2e rad off)"
                                  % (name, m.position_error, m.angle_error))
                    continue
            if now - m.t0 > m.move.duration + self.settle_timeout:
                state = arm.state
                q = np.array(state.positions) if state is not None else arm.q_cmd
                j = int(np.argmax(np.abs(q - arm.q_cmd)))
                self._abort(arm, "%s: did not arrive within %.1f s: joint %s is %.4f rad off its target"
                            % (arm.name, self.settle_timeout, arm.chain.names[j], abs(q[j] - arm.q_cmd[j])))

    def _abort(self, arm, message):
        if arm.motion is not None:
            self._end(arm, False, message)

    def _end(self, arm, success, message):
        """The arm's motion ends this cycle, where the robot last said the arm is; it is measured
        and reported at the end of the cycle, with every other motion that ends in it
        (`message`: text, or a function of the measured motion)."""
        m, arm.motion = arm.motion, None
        state = arm.state
        self._ending.append((arm, m, None if state is None else np.array(state.positions), success, message))

    def _finish_ended(self):
        """Measures the motions that ended this cycle, in one FK batch per arm model (a hundred
        arms that arrive together took 80 ms of FK one at a time, past the robots' watchdog),
        then reports them: FK of the joints the robot reported, against the goal pose, or the
        FK of a joint move's goal."""
        ending, self._ending = self._ending, []
        groups = {}
        for arm, m, q, _, _ in ending:
            if q is None:
                continue                        # the robot never answered: nothing measured
            end = getattr(m.move, "end", None)
            if m.target_pose is None and (end is None or np.shape(end) != q.shape):
                m.position_error = m.angle_error = 0.0
                continue
            groups.setdefault(id(arm.chain), (arm.chain, []))[1].append((m, q, end))
        for chain, items in groups.values():
            current = tool_poses(chain, np.array([q for _, q, _ in items]), self.compiled)
            goals = [m.target_pose for m, _, _ in items]
            missing = [k for k, g in enumerate(goals) if g is None]
            if missing:
                reached = tool_poses(chain, np.array([items[k][2] for k in missing]), self.compiled)
                for k, pose in zip(missing, reached):
                    goals[k] = pose
            e = pose_errors(current, np.array(goals), self.compiled)
            ep, er = np.linalg.norm(e[:, :3], axis=1).tolist(), np.linalg.norm(e[:, 3:], axis=1).tolist()
            for (m, _, _), p, r in zip(items, ep, er):
                m.position_error, m.angle_error = p, r
        for _, m, _, success, message in ending:
            m.finish(success, message(m) if callable(message) else message)

    def stats(self):
        with self._lock:
            out = {}
            for arm in self.arms.values():
                st = arm.state
                out[arm.name] = dict(self.links.counters(arm.index), **{
                    "mode": st.mode if st else None,
                    "robot_dropped": st.commands_dropped if st else None,
                    "robot_clamped_frames": st.frames_clamped if st else None,
                    "lag_rad": arm.lag, "following_errors": arm.following_errors,
                    "tracking_misses": arm.tracking_misses, "moving": arm.motion is not None,
                })
            return out
