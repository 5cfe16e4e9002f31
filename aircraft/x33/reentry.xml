<?xml version="1.0"?>
<!--
  Initial condition of the paper's Section 4 case: X-33 in reentry, H = 40 km, V = 2500 m/s.
  Attitude (a modelling choice; the paper gives none): wings level (bank 0), alpha 0,
  sideslip 0, flight-path angle 0, heading east. The controller then steps to the paper's
  commands bank 2 deg, alpha 4 deg, sideslip 0 deg. Altitude is geometric above sea level.
-->
<initialize name="reentry">
  <latitude unit="DEG">34.0</latitude>
  <longitude unit="DEG">-118.0</longitude>
  <altitude unit="M">40000.0</altitude>
  <vt unit="M/S">2500.0</vt>
  <alpha unit="DEG">0.0</alpha>
  <beta unit="DEG">0.0</beta>
  <gamma unit="DEG">0.0</gamma>
  <phi unit="DEG">0.0</phi>
  <psi unit="DEG">90.0</psi>
  <p unit="RAD/SEC">0.0</p>
  <q unit="RAD/SEC">0.0</q>
  <r unit="RAD/SEC">0.0</r>
</initialize>
