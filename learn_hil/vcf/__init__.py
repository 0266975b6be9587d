"""The virtual Crazyflie: CRTP-over-UDP servers in front of one real-time simulated world.

    from learn_hil.vcf import VirtualFleet
    with VirtualFleet(mission) as fleet:      # udp://127.0.0.1:19850+i, one per mission drone
        fly(fleet.uris)                       # any cflib client, unmodified
        fleet.inject(2, "silent")             # faults: latency (ms=), log_loss (p=), silent,
                                              #         low_battery (vbat= | drop_v=), clear

Modules, one idea each:
    crtp        packet/header codec and port numbers
    toc         log/param tables of contents (v2), content-derived CRCs
    logvars     the log variables (firmware-like names + wire.APP_LOG_GROUPS), snapshot layout
    logging     log blocks (limits, errnos) and the 10 ms scheduler
    params      param table: read / write echo / misc (set by name, defaults, push)
    memory      the 4096-byte trajectory memory (0x12)
    hlcommander high-level commander (takeoff, land, go_to, trajectories, spiral, stop) on
                learn_hil.trajectory (PiecewisePolynomial, TrajectoryBatch, onboard_planner)
    supervisor  arming, emergency stop (both paths) and its watchdog, state bitfield
    faults      fault state and the battery model
    drone       one virtual drone: protocol dispatch + onboard state + log snapshot
    server      ONE protocol thread serving every drone's UDP socket (replies before log data)
    loop        the real-time 100 Hz onboard loop of all drones (deadline-miss counting)
    flight      what a flight controller hands the loop (FlightOut)
    simworld    the real Simulator + the onboard controllers (C core at learn.ctrlHz / SBC)
    fleet       VirtualFleet; bench: `learn-hil bench vcf` (ground side: learn_hil.fleet.connect.DroneLink)
"""

from learn_hil.vcf.fleet import VirtualFleet

__all__ = ["VirtualFleet"]
