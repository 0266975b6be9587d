"""`run_mission`: the ONE flight loop, through cflib, for real and virtual drones alike.

connect all (parallel, TOC cache) -> start log blocks -> params set and verified -> pre-flight
checks -> upload + read-back verify + define trajectory -> arm -> take off all -> hover ->
start every trajectory back to back -> monitor (link, geofence, tracking error, battery, flight
time) -> hold at the goals -> land all (at their goals) -> disconnect. Everything that can be
checked without moving a drone (backend, plan, packing, log budget, policy hash) is checked
before the first link opens; the recording is closed on every exit path.

The phases (take-off, hover, trajectory, hold, landing) are timed on the drones' clocks, the
clocks their trajectories run on, as the recording's timeline maps them (`_Flight.timeline_s`).
A real fleet's clocks run in real time. A virtual fleet's run slower when the machine cannot
keep up, or when asked (`sim_speed`); then the ground waits for them (at most `MAX_SLOWDOWN`
times each phase in wall time), so it never lands a drone that is still on its way.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from learn_hil.errors import FleetError, LearnHilError
from learn_hil.fleet import safety as sf
from learn_hil.fleet.backends import open_backend, resolve_backend
from learn_hil.fleet.connect import DEFAULT_TOC_CACHE, close_all, connect_all, run_parallel
from learn_hil.fleet.logblocks import (
    GROUND_ONLY_COLUMNS,
    RADIO_BUDGET_PACKETS_S,
    VIRTUAL_BUDGET_PACKETS_S,
    plan_log_blocks,
)
from learn_hil.fleet.preflight import (
    check_drone,
    expected_policy_hash,
    flight_params,
    policy_handover,
    set_params,
)
from learn_hil.fleet.progress import Progress
from learn_hil.fleet.recording import Clock, log_path, onboard_metadata, open_recorder
from learn_hil.fleet.state import DroneState
from learn_hil.fleet.summary import LANDED_Z_M, FlightSummary, drone_summaries
from learn_hil.fleet.upload import pack_trajectory, upload_trajectory

LOOP_PERIOD_S = 0.05
MAX_SLOWDOWN = 5.0  # a phase waits at most this many times its length for the drones' clocks
SLOW_CLOCK_WARN = 0.9  # drones' clocks slower than this fraction of real time are reported


class _Flight:
    """State of one run of the loop (kept out of run_mission to keep each step small)."""

    def __init__(self, mission, states: list[DroneState], trajectories: dict, recorder, guard: sf.SafetyGuard,
                 progress: Progress, clock: Clock):
        self.mission = mission
        self.states = states
        self.trajectories = trajectories
        self.recorder = recorder
        self.guard = guard
        self.progress = progress
        self.clock = clock
        self.events: list[dict] = []
        self.fence = sf.geofence_of(mission)
        self.min_sep_m = float("inf")
        self.collisions = 0
        self._in_contact: set[tuple[int, int]] = set()
        self.t_traj0: float | None = None
        self.airborne = False
        self.landing = False
        self.policy_engaged = False
        self.min_battery = {s.link.drone_id: float("inf") for s in states}
        self.rows = {s.link.drone_id: 0 for s in states}
        self._warned_track: set[int] = set()
        self._last_event_t = float("-inf")
        self._warned_slow = False

    # -- events and data -------------------------------------------------------------------
    def timeline_s(self) -> float:
        """Now on the recording's timeline: by the drones' clocks (the newest among the active
        drones) once samples arrive, else the host clock. Never ahead of the host clock."""
        wall = self.clock()
        by_drone = [t for t in (s.timeline_s(self.clock.t0) for s in self.active()) if t is not None]
        return min(wall, max(by_drone)) if by_drone else wall

    def event(self, level: str, text: str, drone_id: int | None = None) -> None:
        t = max(self.timeline_s(), self._last_event_t)
        self._last_event_t = t
        self.events.append({"t_s": round(t, 3), "level": level, "text": text, "drone_id": drone_id})
        self.recorder.add_event(t, level, text, drone_id)
        if level in ("warning", "error"):
            self.progress.message(f"[{t:6.1f}s] {level}: {text}")

    def flush_samples(self, *, final: bool = False) -> None:
        for s in self.states:
            if s.assembler is None:
                continue
            cols = s.assembler.drain(flush=final)
            if cols is None:
                continue
            onboard_ms = cols.pop("onboard_ms")
            offset = s.clock_offset_s if np.isfinite(s.clock_offset_s) else time.monotonic()
            cols["t_s"] = onboard_ms / 1000.0 + offset - self.clock.t0
            cols["onboard_ms"] = (onboard_ms % (1 << 32)).astype(np.uint32)
            est = cols.pop("est_pos_m", None)
            if "pos_m" not in cols and est is not None:
                cols["pos_m"] = est
            for key in GROUND_ONLY_COLUMNS:
                cols.pop(key, None)
            if "battery_v" in cols:
                vb = cols["battery_v"][np.isfinite(cols["battery_v"])]
                if vb.size:
                    self.min_battery[s.link.drone_id] = min(self.min_battery[s.link.drone_id], float(vb.min()))
            self.rows[s.link.drone_id] += len(onboard_ms)
            self.recorder.add_samples(s.link.drone_id, cols)

    # -- commands to every active drone ------------------------------------------------------
    def active(self) -> list[DroneState]:
        return [s for s in self.states if s.status != "lost"]

    def command_all(self, fn, states=None) -> None:
        for s in self.active() if states is None else states:
            try:
                fn(s)
            except Exception as exc:  # noqa: BLE001 - one broken link must not stop the others
                self.event("error", f"command failed: {exc}", s.link.drone_id)

    def engage_policy(self, on: bool) -> None:
        """Switch the onboard policy on (after take-off) or off (before landing) on every drone.

        Only with `policy.takeoff_landing: classic`; a drone that does not echo within the
        timeout is reported and keeps flying what it flies."""
        if not policy_handover(self.mission) or self.policy_engaged == on:
            return
        self.policy_engaged = on
        timeout_s = min(self.mission.safety.reply_timeout_s, 0.5)
        self.command_all(lambda s: s.link.set_param("learn.enable", 1 if on else 0, timeout_s))
        self.event("info", "policy engaged" if on else "policy disengaged: the stock controller lands")

    def land_all(self, reason: str) -> None:
        if self.landing:
            return
        self.landing = True
        self.engage_policy(False)
        self.event("info" if reason == "mission complete" else "warning", f"landing all drones: {reason}")
        land_s = self.mission.safety.land_duration_s

        def land(s: DroneState) -> None:
            s.phase = "landing"
            s.link.cf.high_level_commander.land(0.0, land_s, yaw=s.drone.final_yaw_rad)

        self.command_all(land)
        # A lost drone may still hear us even if we do not hear it.
        self.command_all(lambda s: s.link.cf.high_level_commander.land(0.0, land_s, yaw=s.drone.final_yaw_rad),
                         [s for s in self.states if s.status == "lost"])

    def emergency_stop_all(self, reason: str) -> None:
        self.event("error", f"emergency stop: {reason}")

        def stop(s: DroneState) -> None:
            s.phase = "stopped"
            s.link.cf.supervisor.send_emergency_stop()

        self.command_all(stop, self.states)

    # -- monitoring ----------------------------------------------------------------------------
    def plan_point(self, s: DroneState, t: float) -> np.ndarray | None:
        if not self.airborne or self.landing:
            return None
        if self.t_traj0 is None:
            if s.phase != "hover":
                return None
            x, y, _ = s.drone.start_m
            return np.array([x, y, self.mission.takeoff.height_m])
        traj = self.trajectories[s.link.drone_id]
        return np.asarray(traj.evaluate(t - self.t_traj0))[:3]

    def monitor(self) -> None:
        """One pass of every check; may start landing (abort)."""
        now_mono = time.monotonic()
        t = self.timeline_s()
        self.flush_samples()
        safety = self.mission.safety
        for s in self.active():
            silent_s = now_mono - s.link.last_rx_s
            if s.link.lost.is_set() or silent_s > safety.link_lost_timeout_s:
                s.status, s.phase, s.lost_at_s = "lost", "lost", t
                why = s.link.lost_reason or f"no packet for {silent_s:.1f} s"
                self.event("error", f"link lost: {why}", s.link.drone_id)
                if self.airborne and safety.on_link_lost == "land_all":
                    self.guard.request_abort(f"link to {s.name} lost")
                continue
            pos = s.pos_m
            if self.airborne and np.isfinite(pos).all() and sf.outside_geofence(pos, self.fence):
                self.guard.request_abort(f"{s.name} left the geofence at {np.round(pos, 2).tolist()}")
            want = self.plan_point(s, t)
            if want is not None and np.isfinite(pos).all():
                err = float(np.linalg.norm(pos - want))
                s.track_err_m = err
                s.max_track_err_m = max(s.max_track_err_m, err)
                if err > sf.TRACKING_ABORT_M:
                    self.guard.request_abort(f"{s.name} is {err:.2f} m off its plan")
                elif err > sf.TRACKING_WARN_M and s.link.drone_id not in self._warned_track:
                    self._warned_track.add(s.link.drone_id)
                    self.event("warning", f"tracking error {err:.2f} m", s.link.drone_id)
            if self.airborne and not self.landing and s.battery_v < safety.min_battery_v:
                self.guard.request_abort(f"{s.name} battery {s.battery_v:.2f} V below {safety.min_battery_v} V")
        if self.airborne:
            pos = np.array([s.pos_m for s in self.states])
            lost = [i for i, s in enumerate(self.states) if s.status == "lost"]
            pos[lost] = np.nan
            pos[pos[:, 2] < LANDED_Z_M] = np.nan  # on the ground (or on a pad next to another)
            d, pair = sf.min_pairwise_distance(pos)
            self.min_sep_m = min(self.min_sep_m, d)
            if pair is not None and d < sf.COLLISION_DISTANCE_M:
                if pair not in self._in_contact:
                    self._in_contact.add(pair)
                    self.collisions += 1
                    a, b = self.states[pair[0]].name, self.states[pair[1]].name
                    self.event("error", f"collision between {a} and {b} ({d:.3f} m)")
            elif pair is not None:
                self._in_contact.clear()
        if self.clock() > safety.max_flight_time_s and self.airborne:
            self.guard.request_abort(f"flight time above safety.max_flight_time_s = {safety.max_flight_time_s} s")
        self.progress.update(t, self.states)

    def wait(self, duration_s: float, *, stop_on_abort: bool = True) -> bool:
        """Monitor until the drones' clocks have run `duration_s` (at most MAX_SLOWDOWN times
        that in wall time); False as soon as an abort is requested (if stop_on_abort)."""
        wall0, t0 = time.monotonic(), self.timeline_s()
        wall_end = wall0 + MAX_SLOWDOWN * duration_s + 1.0
        while self.timeline_s() - t0 < duration_s:
            self.monitor()
            if stop_on_abort and self.guard.abort.is_set():
                return False
            if not self.active():
                return False
            if time.monotonic() > wall_end:
                self.event("warning", f"the drones' clocks ran {self.timeline_s() - t0:.1f} s in "
                                      f"{time.monotonic() - wall0:.1f} s: going on without waiting for them")
                return True
            time.sleep(LOOP_PERIOD_S)
        self._check_clock_rate(self.timeline_s() - t0, time.monotonic() - wall0)
        return True

    def _check_clock_rate(self, ran_s: float, wall_s: float) -> None:
        if self._warned_slow or wall_s < 1.0 or ran_s >= SLOW_CLOCK_WARN * wall_s:
            return
        self._warned_slow = True
        self.event("warning", f"the drones' clocks run at {ran_s / wall_s:.2f}x real time: the phases "
                              "wait for them (a virtual fleet on a busy machine; --sim-speed slows it evenly)")

    def land_and_wait(self, reason: str) -> None:
        self.land_all(reason)
        land_s = self.mission.safety.land_duration_s
        t0, wall0 = self.timeline_s(), time.monotonic()
        limit_s = land_s + sf.EMERGENCY_GRACE_S
        while True:
            self.monitor()
            ran_s = self.timeline_s() - t0
            down = all(np.isfinite(s.pos_m).all() and s.pos_m[2] < LANDED_Z_M for s in self.active())
            if (down and ran_s >= land_s + 0.3) or not self.active():
                break
            if self.guard.emergency.is_set():
                self.emergency_stop_all("second interrupt from the operator")
                return
            if ran_s > limit_s or time.monotonic() - wall0 > MAX_SLOWDOWN * limit_s:
                self.emergency_stop_all(f"not down {limit_s:.1f} s after the land command")
                return
            time.sleep(LOOP_PERIOD_S)
        self.command_all(lambda s: s.link.cf.high_level_commander.stop())
        for s in self.active():
            s.phase = "landed"

    # -- the sequence ------------------------------------------------------------------------
    def fly(self) -> tuple[str, str]:
        m = self.mission
        if self.guard.abort.is_set():
            return "aborted", f"{self.guard.reason} (before take-off; nothing moved)"
        # cflib sends a zero setpoint when it closes a link, which stops a drone's motors for 2 s; a
        # drone reconnected within those 2 s ignores the high-level commander until told that the
        # low-level setpoint stream has ended.
        self.command_all(lambda s: s.link.cf.commander.send_notify_setpoint_stop())
        self.command_all(lambda s: s.link.cf.supervisor.send_arming_request(True))
        for s in self.states:
            s.phase = "armed"
        self.event("info", "armed")
        self.airborne = True

        def takeoff(s: DroneState) -> None:
            s.phase = "takeoff"
            # at the drone's own yaw (cflib's default is yaw 0): the trajectory starts from it, and a
            # policy that sees the world in its heading frame must not be handed a yaw step
            s.link.cf.high_level_commander.takeoff(m.takeoff.height_m, m.takeoff.duration_s,
                                                   yaw=s.drone.start_yaw_rad)

        self.command_all(takeoff)
        self.event("info", f"take off to {m.takeoff.height_m} m")
        ok = self.wait(m.takeoff.duration_s)
        if ok:
            for s in self.active():
                s.phase = "hover"
            self.engage_policy(True)
            ok = self.wait(max(m.trajectory.hover_before_s, 0.3))
        if ok:
            def start(s: DroneState) -> None:
                s.phase = "trajectory"
                s.link.cf.high_level_commander.start_trajectory(1, time_scale=1.0, relative_position=False)

            self.t_traj0 = self.timeline_s()
            self.command_all(start)
            self.event("info", "trajectories started")
            total = max(float(tr.total_duration_s) for tr in self.trajectories.values())
            ok = self.wait(total)
        if ok:
            for s in self.active():
                s.phase = "hold"
            ok = self.wait(m.trajectory.hover_after_s)
        if ok:
            self.land_and_wait("mission complete")
            lost = [s.name for s in self.states if s.status == "lost"]
            if lost:
                return "completed", f"link lost to {', '.join(lost)}; the others continued"
            return "completed", ""
        reason = self.guard.reason or "every drone lost"
        self.land_and_wait(reason)
        return "aborted", reason


def prepare(mission, backend: str) -> tuple[str, dict, dict, tuple[str | None, str]]:
    """Everything checked before a drone moves: backend, plans, packing, policy hash."""
    from learn_hil.trajectory import plan_mission

    resolved = resolve_backend(mission, backend)
    trajectories = plan_mission(mission)
    missing = [d.name for d in mission.fleet if d.id not in trajectories]
    if missing:
        raise FleetError(f"the planner returned no trajectory for {', '.join(missing)}")
    packed = {d.id: pack_trajectory(trajectories[d.id], mission.trajectory.format, drone_name=d.name)
              for d in mission.fleet}
    budget = RADIO_BUDGET_PACKETS_S if resolved == "radio" else VIRTUAL_BUDGET_PACKETS_S
    plan_log_blocks(mission.telemetry.groups, mission.telemetry.rate_hz, n_drones=len(mission.fleet),
                    budget_packets_s=budget)
    return resolved, trajectories, packed, expected_policy_hash(mission)


def run_mission(mission, *, backend: str = "auto", out_dir: str | Path = "logs", viewer: str = "none",
                progress: bool = True, faults=None, cache_dir: str | Path | None = DEFAULT_TOC_CACHE,
                base_port: int | None = None, on_ready=None, fleet_process: bool | None = None,
                sim_speed: float = 1.0) -> FlightSummary:
    """Fly `mission` and return its summary (the recording is in `summary.log_path`).

    Raises a LearnHilError (nothing has moved) when the mission cannot be flown: bad backend,
    plan that does not fit, a drone that does not connect or fails pre-flight.
    `on_ready(flight, target)` is called once every drone is ready to take off (tests inject
    faults through `target.fleet`). `fleet_process`: virtual fleet in a child process (default,
    see `learn_hil.fleet.backends`) or in this one (False). `sim_speed`: the virtual fleet's
    simulated seconds per wall second (below 1: slow motion, see the module docstring).
    """
    resolved, trajectories, packed, (exp_hash, hash_why) = prepare(mission, backend)
    show = Progress(progress)
    clock = Clock()
    timings: dict[str, float] = {}
    states: list[DroneState] = []
    flight: _Flight | None = None
    outcome, reason = "failed", ""
    safety = mission.safety
    with open_backend(mission, resolved, faults=faults, base_port=base_port, fleet_process=fleet_process,
                      sim_speed=sim_speed) as target:
        path = log_path(out_dir, mission)
        recorder = None

        def open_rec(extra: dict[str, str] | None = None):
            nonlocal recorder
            if recorder is None:
                recorder = open_recorder(out_dir, mission, trajectories=trajectories, backend=resolved,
                                         policy_hash=exp_hash, viewer=viewer, path=path, extra_metadata=extra)
            return recorder

        guard = sf.SafetyGuard()
        links = []
        try:
            with guard:
                show.message(f"{mission.name}: {len(mission.fleet)} drones, backend {resolved}, log {path}")
                t0 = time.monotonic()
                links = connect_all(target.uris, names=[d.name for d in mission.fleet],
                                    ids=[d.id for d in mission.fleet], timeout_s=safety.connect_timeout_s,
                                    cache_dir=cache_dir)
                timings["connect_s"] = time.monotonic() - t0
                params = flight_params(mission)
                # the recording knows the onboard params replay needs (read in the connect sweep)
                # with the policy handover the app flies the mission trajectory: record it so
                meta = onboard_metadata(links, {**params, "learn.enable": 1} if policy_handover(mission) else params)
                meta["takeoff_landing"] = mission.policy.takeoff_landing
                if mission.policy.checkpoint:
                    meta["policy_checkpoint"] = str(mission.policy.checkpoint)
                open_rec(meta)
                states = [DroneState(link, d) for link, d in zip(links, mission.fleet, strict=True)]
                flight = _Flight(mission, states, trajectories, recorder, guard, show, clock)
                flight.event("info", f"connected {len(links)} drones in {timings['connect_s']:.2f} s ({resolved})")
                flight.event("info", f"policy: {exp_hash or '-'} ({hash_why})")
                budget = RADIO_BUDGET_PACKETS_S if resolved == "radio" else VIRTUAL_BUDGET_PACKETS_S
                plan = plan_log_blocks(mission.telemetry.groups, mission.telemetry.rate_hz,
                                       n_drones=len(states), budget_packets_s=budget,
                                       available=links[0].log_toc_names())
                for note in plan.notes:
                    flight.event("info", note)
                t0 = time.monotonic()
                run_parallel(states, lambda s: s.start_logging(plan, safety.reply_timeout_s),
                             timeout_s=safety.reply_timeout_s, what="log start")
                run_parallel(states, lambda s: set_params(s, params, safety.reply_timeout_s),
                             timeout_s=safety.reply_timeout_s * (len(params) + 1), what="params")
                checks = run_parallel(states, lambda s: check_drone(s, mission, exp_hash,
                                                                    timeout_s=safety.reply_timeout_s + 1.0),
                                      timeout_s=safety.reply_timeout_s + 2.0, what="preflight")
                for s, c in zip(states, checks, strict=True):
                    s.reported_hash = c["policy_hash"]
                    s.phase = "upload"
                timings["preflight_s"] = time.monotonic() - t0
                t0 = time.monotonic()
                run_parallel(states, lambda s: upload_trajectory(s.link, packed[s.link.drone_id],
                                                                 timeout_s=safety.reply_timeout_s * 4),
                             timeout_s=safety.reply_timeout_s * 4, what="trajectory upload")
                timings["upload_s"] = time.monotonic() - t0
                flight.event("info", f"pre-flight passed; {len(states)} trajectories uploaded and verified "
                                     f"in {timings['upload_s']:.2f} s")
                if on_ready is not None:
                    on_ready(flight, target)
                t0 = time.monotonic()
                try:
                    outcome, reason = flight.fly()
                except BaseException as exc:
                    if flight.airborne and not flight.landing:
                        flight.land_and_wait(f"error: {exc}")
                    raise
                timings["flight_s"] = time.monotonic() - t0
                flight.event("info" if outcome == "completed" else "warning", f"flight {outcome} {reason}".strip())
        except LearnHilError as exc:
            if flight is not None:
                flight.event("error", str(exc))
            else:
                open_rec().add_event(clock(), "error", str(exc), None)
            raise
        finally:
            try:
                if flight is not None:
                    flight.flush_samples(final=True)
                close_all(links)
            finally:
                open_rec().close()
    summary = FlightSummary(
        mission=mission.name, backend=resolved, outcome=outcome, reason=reason,
        log_path=str(recorder.path), duration_s=clock(), drones=drone_summaries(flight, states, mission),
        events=flight.events if flight else [], min_separation_m=flight.min_sep_m if flight else float("inf"),
        collisions=flight.collisions if flight else 0, log_rate_hz=plan.rate_hz, log_blocks=len(plan.blocks),
        timings_s={k: round(v, 3) for k, v in timings.items()})
    return summary
