"""learn-hil: hardware-in-the-loop testbed and ground control for Crazyflie swarms flying LEARN.

Importing this package must stay cheap: no torch, cflib or rerun at import time.
"""

__version__ = "0.1.0"
