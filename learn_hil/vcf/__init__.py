"""The virtual Crazyflie: CRTP-over-UDP servers in front of one real-time simulated world."""

from learn_hil.vcf.fleet import VirtualFleet

__all__ = ["VirtualFleet"]
