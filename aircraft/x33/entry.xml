<?xml version="1.0"?>
<!--
  Initial condition of the entry segment (scenario `entry`, campaign `manoeuvres`): the X-33 at
  50 km and 3,300 m/s (Mach 10.0 in JSBSim's US76), descending at a flight-path angle of -0.5 deg, at
  the angle of attack its schedule commands there (30 deg), wings level, heading east.
  A modelling choice inside the aerodynamic tables (Mach 4-12, alpha 0-40 deg): the X-33's
  envelope ran to about Mach 15, and entry control runs to the terminal-area hand-over near
  Mach 3 (Hall, Gallaher and Hendrix, AIAA-98-4411). At 30 deg the clean lift coefficient
  (0.40) is about what an equilibrium glide needs at this speed (0.33), so the vehicle
  neither skips out nor dives while it banks. Altitude is geometric above sea level.
-->
<initialize name="entry">
  <latitude unit="DEG">34.0</latitude>
  <longitude unit="DEG">-118.0</longitude>
  <altitude unit="M">50000.0</altitude>
  <vt unit="M/S">3300.0</vt>
  <alpha unit="DEG">30.0</alpha>
  <beta unit="DEG">0.0</beta>
  <gamma unit="DEG">-0.5</gamma>
  <phi unit="DEG">0.0</phi>
  <psi unit="DEG">90.0</psi>
  <p unit="RAD/SEC">0.0</p>
  <q unit="RAD/SEC">0.0</q>
  <r unit="RAD/SEC">0.0</r>
</initialize>
