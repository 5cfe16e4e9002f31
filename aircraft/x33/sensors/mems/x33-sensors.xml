<?xml version="1.0"?>
<!--
  Sensor profile 'mems': Consumer MEMS IMU (TDK InvenSense ICM-42688-P), 16-bit, with an EKF attitude.
  Written by tools/sensor_profiles.py from aircraft/x33/sensors/profiles.toml (edit that
  file, then `make sensors`); every number's source: aircraft/x33/README.md, "Sensors".
  IMU noise is white, discretised at the 250 Hz frame: sigma = density / sqrt(frame).
  Navigation and air-data errors are stationary Gauss-Markov processes (sigma, tau).
  Units: rad, rad/s, ft/s^2, ft, ft/s, psf, degR.
-->
<system name="x33-sensors-mems">
  <property value="0">sensors/ins-zero</property>
  <channel name="IMU" execrate="4">
    <gyro name="sensors/gyro-x">
      <axis>X</axis>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">0.00077269</noise>
      <quantization>
        <bits>16</bits>
        <min>-34.9066</min>
        <max>34.9066</max>
      </quantization>
    </gyro>
    <gyro name="sensors/gyro-y">
      <axis>Y</axis>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">0.00077269</noise>
      <quantization>
        <bits>16</bits>
        <min>-34.9066</min>
        <max>34.9066</max>
      </quantization>
    </gyro>
    <gyro name="sensors/gyro-z">
      <axis>Z</axis>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">0.00077269</noise>
      <quantization>
        <bits>16</bits>
        <min>-34.9066</min>
        <max>34.9066</max>
      </quantization>
    </gyro>
    <accelerometer name="sensors/accel-x">
      <location unit="FT"><x>40</x><y>0</y><z>0</z></location>
      <axis>X</axis>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">0.0356119</noise>
      <quantization>
        <bits>16</bits>
        <min>-514.785</min>
        <max>514.785</max>
      </quantization>
    </accelerometer>
    <accelerometer name="sensors/accel-y">
      <location unit="FT"><x>40</x><y>0</y><z>0</z></location>
      <axis>Y</axis>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">0.0356119</noise>
      <quantization>
        <bits>16</bits>
        <min>-514.785</min>
        <max>514.785</max>
      </quantization>
    </accelerometer>
    <accelerometer name="sensors/accel-z">
      <location unit="FT"><x>40</x><y>0</y><z>0</z></location>
      <axis>Z</axis>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">0.0356119</noise>
      <quantization>
        <bits>16</bits>
        <min>-514.785</min>
        <max>514.785</max>
      </quantization>
    </accelerometer>
    <gyro name="sensors/gyro-x-true">
      <axis>X</axis>
    </gyro>
    <gyro name="sensors/gyro-y-true">
      <axis>Y</axis>
    </gyro>
    <gyro name="sensors/gyro-z-true">
      <axis>Z</axis>
    </gyro>
    <accelerometer name="sensors/accel-x-true">
      <location unit="FT"><x>40</x><y>0</y><z>0</z></location>
      <axis>X</axis>
    </accelerometer>
    <accelerometer name="sensors/accel-y-true">
      <location unit="FT"><x>40</x><y>0</y><z>0</z></location>
      <axis>Y</axis>
    </accelerometer>
    <accelerometer name="sensors/accel-z-true">
      <location unit="FT"><x>40</x><y>0</y><z>0</z></location>
      <axis>Z</axis>
    </accelerometer>
  </channel>
  <channel name="navigation" execrate="4">
    <!-- phi: sigma 0.000872665 rad, tau 637.755 s -->
    <fcs_function name="sensors/ins-phi-w">
      <function><product><value>637.7561020400323</value><sum><difference><property>sensors/gyro-x</property><property>sensors/gyro-x-true</property><value>-0.0005326322180158477</value></difference><product><sin><property>attitude/phi-rad</property></sin><tan><property>attitude/theta-rad</property></tan><difference><property>sensors/gyro-y</property><property>sensors/gyro-y-true</property><value>-0.0005326322180158477</value></difference></product><product><cos><property>attitude/phi-rad</property></cos><tan><property>attitude/theta-rad</property></tan><difference><property>sensors/gyro-z</property><property>sensors/gyro-z-true</property><value>-0.0005326322180158477</value></difference></product></sum></product></function>
    </fcs_function>
    <sensor name="sensors/ins-phi-w0">
      <input>sensors/ins-zero</input>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">0.000872665</noise>
    </sensor>
    <lag_filter name="sensors/ins-phi-walk">
      <input>sensors/ins-phi-w</input>
      <c1>0.001568</c1>
    </lag_filter>
    <switch name="sensors/ins-phi-e0">
      <default value="sensors/ins-phi-e0"/>
      <test value="sensors/ins-phi-w0">simulation/sim-time-sec le 0</test>
    </switch>
    <fcs_function name="sensors/ins-phi-err">
      <function><sum>
        <property>sensors/ins-phi-walk</property>
        <product><property>sensors/ins-phi-e0</property><exp><product><value>-0.001568</value><property>simulation/sim-time-sec</property></product></exp></product>
      </sum></function>
    </fcs_function>
    <summer name="sensors/nav-phi-rad">
      <input>attitude/phi-rad</input>
      <input>sensors/ins-phi-err</input>
      <bias>0.003490658503988659</bias>
    </summer>
    <!-- theta: sigma 0.000872665 rad, tau 637.755 s -->
    <fcs_function name="sensors/ins-theta-w">
      <function><product><value>637.7561020400323</value><difference><product><cos><property>attitude/phi-rad</property></cos><difference><property>sensors/gyro-y</property><property>sensors/gyro-y-true</property><value>-0.0005326322180158477</value></difference></product><product><sin><property>attitude/phi-rad</property></sin><difference><property>sensors/gyro-z</property><property>sensors/gyro-z-true</property><value>-0.0005326322180158477</value></difference></product></difference></product></function>
    </fcs_function>
    <sensor name="sensors/ins-theta-w0">
      <input>sensors/ins-zero</input>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">0.000872665</noise>
    </sensor>
    <lag_filter name="sensors/ins-theta-walk">
      <input>sensors/ins-theta-w</input>
      <c1>0.001568</c1>
    </lag_filter>
    <switch name="sensors/ins-theta-e0">
      <default value="sensors/ins-theta-e0"/>
      <test value="sensors/ins-theta-w0">simulation/sim-time-sec le 0</test>
    </switch>
    <fcs_function name="sensors/ins-theta-err">
      <function><sum>
        <property>sensors/ins-theta-walk</property>
        <product><property>sensors/ins-theta-e0</property><exp><product><value>-0.001568</value><property>simulation/sim-time-sec</property></product></exp></product>
      </sum></function>
    </fcs_function>
    <summer name="sensors/nav-theta-rad">
      <input>attitude/theta-rad</input>
      <input>sensors/ins-theta-err</input>
      <bias>-0.003490658503988659</bias>
    </summer>
    <!-- psi: sigma 0.000872665 rad, tau 637.755 s -->
    <fcs_function name="sensors/ins-psi-w">
      <function><product><value>637.7561020400323</value><quotient><sum><product><sin><property>attitude/phi-rad</property></sin><difference><property>sensors/gyro-y</property><property>sensors/gyro-y-true</property><value>-0.0005326322180158477</value></difference></product><product><cos><property>attitude/phi-rad</property></cos><difference><property>sensors/gyro-z</property><property>sensors/gyro-z-true</property><value>-0.0005326322180158477</value></difference></product></sum><cos><property>attitude/theta-rad</property></cos></quotient></product></function>
    </fcs_function>
    <sensor name="sensors/ins-psi-w0">
      <input>sensors/ins-zero</input>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">0.000872665</noise>
    </sensor>
    <lag_filter name="sensors/ins-psi-walk">
      <input>sensors/ins-psi-w</input>
      <c1>0.001568</c1>
    </lag_filter>
    <switch name="sensors/ins-psi-e0">
      <default value="sensors/ins-psi-e0"/>
      <test value="sensors/ins-psi-w0">simulation/sim-time-sec le 0</test>
    </switch>
    <fcs_function name="sensors/ins-psi-err">
      <function><sum>
        <property>sensors/ins-psi-walk</property>
        <product><property>sensors/ins-psi-e0</property><exp><product><value>-0.001568</value><property>simulation/sim-time-sec</property></product></exp></product>
      </sum></function>
    </fcs_function>
    <summer name="sensors/nav-psi-rad">
      <input>attitude/psi-rad</input>
      <input>sensors/ins-psi-err</input>
      <bias>0.017453292519943295</bias>
    </summer>
    <!-- vn: sigma 0.328084 ft/s, tau 42437.4 s -->
    <fcs_function name="sensors/ins-vn-w">
      <function><product><value>42437.41509739067</value><difference><sum><product><cos><property>attitude/theta-rad</property></cos><cos><property>attitude/psi-rad</property></cos><difference><property>sensors/accel-x</property><property>sensors/accel-x-true</property><value>-0.007854992323347276</value></difference></product><product><sin><property>attitude/phi-rad</property></sin><sin><property>attitude/theta-rad</property></sin><cos><property>attitude/psi-rad</property></cos><difference><property>sensors/accel-y</property><property>sensors/accel-y-true</property><value>-0.007854992323347276</value></difference></product><product><cos><property>attitude/phi-rad</property></cos><sin><property>attitude/theta-rad</property></sin><cos><property>attitude/psi-rad</property></cos><difference><property>sensors/accel-z</property><property>sensors/accel-z-true</property><value>-0.007854992323347276</value></difference></product><product><sin><property>attitude/phi-rad</property></sin><sin><property>attitude/psi-rad</property></sin><difference><property>sensors/accel-z</property><property>sensors/accel-z-true</property><value>-0.007854992323347276</value></difference></product></sum><product><cos><property>attitude/phi-rad</property></cos><sin><property>attitude/psi-rad</property></sin><difference><property>sensors/accel-y</property><property>sensors/accel-y-true</property><value>-0.007854992323347276</value></difference></product></difference></product></function>
    </fcs_function>
    <sensor name="sensors/ins-vn-w0">
      <input>sensors/ins-zero</input>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">0.328084</noise>
    </sensor>
    <lag_filter name="sensors/ins-vn-walk">
      <input>sensors/ins-vn-w</input>
      <c1>2.3564112499999994e-05</c1>
    </lag_filter>
    <switch name="sensors/ins-vn-e0">
      <default value="sensors/ins-vn-e0"/>
      <test value="sensors/ins-vn-w0">simulation/sim-time-sec le 0</test>
    </switch>
    <fcs_function name="sensors/ins-vn-err">
      <function><sum>
        <property>sensors/ins-vn-walk</property>
        <product><property>sensors/ins-vn-e0</property><exp><product><value>-2.3564112499999994e-05</value><property>simulation/sim-time-sec</property></product></exp></product>
      </sum></function>
    </fcs_function>
    <summer name="sensors/nav-vn-fps">
      <input>velocities/v-north-fps</input>
      <input>sensors/ins-vn-err</input>
    </summer>
    <!-- ve: sigma 0.328084 ft/s, tau 42437.4 s -->
    <fcs_function name="sensors/ins-ve-w">
      <function><product><value>42437.41509739067</value><difference><sum><product><cos><property>attitude/theta-rad</property></cos><sin><property>attitude/psi-rad</property></sin><difference><property>sensors/accel-x</property><property>sensors/accel-x-true</property><value>-0.007854992323347276</value></difference></product><product><sin><property>attitude/phi-rad</property></sin><sin><property>attitude/theta-rad</property></sin><sin><property>attitude/psi-rad</property></sin><difference><property>sensors/accel-y</property><property>sensors/accel-y-true</property><value>-0.007854992323347276</value></difference></product><product><cos><property>attitude/phi-rad</property></cos><cos><property>attitude/psi-rad</property></cos><difference><property>sensors/accel-y</property><property>sensors/accel-y-true</property><value>-0.007854992323347276</value></difference></product><product><cos><property>attitude/phi-rad</property></cos><sin><property>attitude/theta-rad</property></sin><sin><property>attitude/psi-rad</property></sin><difference><property>sensors/accel-z</property><property>sensors/accel-z-true</property><value>-0.007854992323347276</value></difference></product></sum><product><sin><property>attitude/phi-rad</property></sin><cos><property>attitude/psi-rad</property></cos><difference><property>sensors/accel-z</property><property>sensors/accel-z-true</property><value>-0.007854992323347276</value></difference></product></difference></product></function>
    </fcs_function>
    <sensor name="sensors/ins-ve-w0">
      <input>sensors/ins-zero</input>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">0.328084</noise>
    </sensor>
    <lag_filter name="sensors/ins-ve-walk">
      <input>sensors/ins-ve-w</input>
      <c1>2.3564112499999994e-05</c1>
    </lag_filter>
    <switch name="sensors/ins-ve-e0">
      <default value="sensors/ins-ve-e0"/>
      <test value="sensors/ins-ve-w0">simulation/sim-time-sec le 0</test>
    </switch>
    <fcs_function name="sensors/ins-ve-err">
      <function><sum>
        <property>sensors/ins-ve-walk</property>
        <product><property>sensors/ins-ve-e0</property><exp><product><value>-2.3564112499999994e-05</value><property>simulation/sim-time-sec</property></product></exp></product>
      </sum></function>
    </fcs_function>
    <summer name="sensors/nav-ve-fps">
      <input>velocities/v-east-fps</input>
      <input>sensors/ins-ve-err</input>
    </summer>
    <!-- vd: sigma 0.328084 ft/s, tau 42437.4 s -->
    <fcs_function name="sensors/ins-vd-w">
      <function><product><value>42437.41509739067</value><difference><sum><product><sin><property>attitude/phi-rad</property></sin><cos><property>attitude/theta-rad</property></cos><difference><property>sensors/accel-y</property><property>sensors/accel-y-true</property><value>-0.007854992323347276</value></difference></product><product><cos><property>attitude/phi-rad</property></cos><cos><property>attitude/theta-rad</property></cos><difference><property>sensors/accel-z</property><property>sensors/accel-z-true</property><value>-0.007854992323347276</value></difference></product></sum><product><sin><property>attitude/theta-rad</property></sin><difference><property>sensors/accel-x</property><property>sensors/accel-x-true</property><value>-0.007854992323347276</value></difference></product></difference></product></function>
    </fcs_function>
    <sensor name="sensors/ins-vd-w0">
      <input>sensors/ins-zero</input>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">0.328084</noise>
    </sensor>
    <lag_filter name="sensors/ins-vd-walk">
      <input>sensors/ins-vd-w</input>
      <c1>2.3564112499999994e-05</c1>
    </lag_filter>
    <switch name="sensors/ins-vd-e0">
      <default value="sensors/ins-vd-e0"/>
      <test value="sensors/ins-vd-w0">simulation/sim-time-sec le 0</test>
    </switch>
    <fcs_function name="sensors/ins-vd-err">
      <function><sum>
        <property>sensors/ins-vd-walk</property>
        <product><property>sensors/ins-vd-e0</property><exp><product><value>-2.3564112499999994e-05</value><property>simulation/sim-time-sec</property></product></exp></product>
      </sum></function>
    </fcs_function>
    <summer name="sensors/nav-vd-fps">
      <input>velocities/v-down-fps</input>
      <input>sensors/ins-vd-err</input>
    </summer>
    <!-- h: sigma 32.8084 ft, tau 100 s -->
    <sensor name="sensors/ins-h-w">
      <input>sensors/ins-zero</input>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">7336.25</noise>
    </sensor>
    <sensor name="sensors/ins-h-w0">
      <input>sensors/ins-zero</input>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">32.8084</noise>
    </sensor>
    <lag_filter name="sensors/ins-h-walk">
      <input>sensors/ins-h-w</input>
      <c1>0.01</c1>
    </lag_filter>
    <switch name="sensors/ins-h-e0">
      <default value="sensors/ins-h-e0"/>
      <test value="sensors/ins-h-w0">simulation/sim-time-sec le 0</test>
    </switch>
    <fcs_function name="sensors/ins-h-err">
      <function><sum>
        <property>sensors/ins-h-walk</property>
        <product><property>sensors/ins-h-e0</property><exp><product><value>-0.01</value><property>simulation/sim-time-sec</property></product></exp></product>
      </sum></function>
    </fcs_function>
    <summer name="sensors/nav-h-ft">
      <input>position/h-sl-ft</input>
      <input>sensors/ins-h-err</input>
    </summer>
  </channel>
  <channel name="air data" execrate="4">
    <!-- p: sigma 0.01 (relative), tau 100 s -->
    <sensor name="sensors/ins-p-w">
      <input>sensors/ins-zero</input>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">2.23609</noise>
    </sensor>
    <sensor name="sensors/ins-p-w0">
      <input>sensors/ins-zero</input>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">0.01</noise>
    </sensor>
    <lag_filter name="sensors/ins-p-walk">
      <input>sensors/ins-p-w</input>
      <c1>0.01</c1>
    </lag_filter>
    <switch name="sensors/ins-p-e0">
      <default value="sensors/ins-p-e0"/>
      <test value="sensors/ins-p-w0">simulation/sim-time-sec le 0</test>
    </switch>
    <fcs_function name="sensors/ins-p-err">
      <function><sum>
        <property>sensors/ins-p-walk</property>
        <product><property>sensors/ins-p-e0</property><exp><product><value>-0.01</value><property>simulation/sim-time-sec</property></product></exp></product>
      </sum></function>
    </fcs_function>
    <fcs_function name="sensors/ad-p-psf">
      <function><product>
        <property>atmosphere/P-psf</property>
        <sum><value>1</value><property>sensors/ins-p-err</property></sum>
      </product></function>
    </fcs_function>
    <!-- qbar: sigma 0.01 (relative), tau 100 s -->
    <sensor name="sensors/ins-qbar-w">
      <input>sensors/ins-zero</input>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">2.23609</noise>
    </sensor>
    <sensor name="sensors/ins-qbar-w0">
      <input>sensors/ins-zero</input>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">0.01</noise>
    </sensor>
    <lag_filter name="sensors/ins-qbar-walk">
      <input>sensors/ins-qbar-w</input>
      <c1>0.01</c1>
    </lag_filter>
    <switch name="sensors/ins-qbar-e0">
      <default value="sensors/ins-qbar-e0"/>
      <test value="sensors/ins-qbar-w0">simulation/sim-time-sec le 0</test>
    </switch>
    <fcs_function name="sensors/ins-qbar-err">
      <function><sum>
        <property>sensors/ins-qbar-walk</property>
        <product><property>sensors/ins-qbar-e0</property><exp><product><value>-0.01</value><property>simulation/sim-time-sec</property></product></exp></product>
      </sum></function>
    </fcs_function>
    <fcs_function name="sensors/ad-qbar-psf">
      <function><product>
        <property>aero/qbar-psf</property>
        <sum><value>1</value><property>sensors/ins-qbar-err</property></sum>
      </product></function>
    </fcs_function>
    <!-- T: sigma 3.6 degR, tau 100 s -->
    <sensor name="sensors/ins-T-w">
      <input>sensors/ins-zero</input>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">804.993</noise>
    </sensor>
    <sensor name="sensors/ins-T-w0">
      <input>sensors/ins-zero</input>
      <noise variation="ABSOLUTE" distribution="GAUSSIAN">3.6</noise>
    </sensor>
    <lag_filter name="sensors/ins-T-walk">
      <input>sensors/ins-T-w</input>
      <c1>0.01</c1>
    </lag_filter>
    <switch name="sensors/ins-T-e0">
      <default value="sensors/ins-T-e0"/>
      <test value="sensors/ins-T-w0">simulation/sim-time-sec le 0</test>
    </switch>
    <fcs_function name="sensors/ins-T-err">
      <function><sum>
        <property>sensors/ins-T-walk</property>
        <product><property>sensors/ins-T-e0</property><exp><product><value>-0.01</value><property>simulation/sim-time-sec</property></product></exp></product>
      </sum></function>
    </fcs_function>
    <summer name="sensors/ad-T-R">
      <input>atmosphere/T-R</input>
      <input>sensors/ins-T-err</input>
    </summer>
  </channel>
</system>
