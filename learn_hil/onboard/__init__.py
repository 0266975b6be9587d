"""The onboard loop as it runs on a Crazyflie: goal, ToF frames, neighbor table, policy step."""
