<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ThrustStand" guid="{9b557a42-2a72-9acd-7b82-c736a08fce4e}" description="Resonance thrust stand of NAVWEPS Report 8354 (1963): burning rocket motor on springs, 1-DOF or 2-DOF, driven by the 1963 mag-amp/DC-motor/eccentric-weight power train or an electrodynamic shaker" generationTool="skytop fmi2 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="ThrustStand" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="ft" factor="3.280839895013123"/>
      <DisplayUnit name="in" factor="39.37007874015748"/>
      <DisplayUnit name="mm" factor="1000.0"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
      <DisplayUnit name="ft/s2" factor="3.280839895013123"/>
      <DisplayUnit name="g" factor="0.10197162129779283"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
      <DisplayUnit name="slug" factor="0.06852176585679176"/>
      <DisplayUnit name="lbm" factor="2.2046226218487757"/>
    </Unit>
    <Unit name="kg.m">
      <BaseUnit kg="1" m="1"/>
      <DisplayUnit name="slug.ft" factor="0.2248089430997105"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
      <DisplayUnit name="slug.ft2" factor="0.7375621492772654"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
      <DisplayUnit name="lbf" factor="0.2248089430997105"/>
    </Unit>
    <Unit name="N.s">
      <BaseUnit kg="1" m="1" s="-1"/>
      <DisplayUnit name="lbf.s" factor="0.2248089430997105"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
      <DisplayUnit name="lbf/ft" factor="0.06852176585679176"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
      <DisplayUnit name="lbf.s/ft" factor="0.06852176585679176"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
      <DisplayUnit name="lbf.ft/rad" factor="0.7375621492772654"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
      <DisplayUnit name="lbf.ft.s/rad" factor="0.7375621492772654"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
      <DisplayUnit name="ms" factor="1000.0"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="rpm" factor="9.549296585513721"/>
      <DisplayUnit name="cps" factor="0.15915494309189535"/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
      <DisplayUnit name="mA" factor="1000.0"/>
    </Unit>
    <Unit name="Ohm">
      <BaseUnit kg="1" m="2" s="-3" A="-2"/>
    </Unit>
    <Unit name="V.s/rad">
      <BaseUnit kg="1" m="2" s="-2" A="-1" rad="-1"/>
    </Unit>
    <Unit name="V/A">
      <BaseUnit kg="1" m="2" s="-3" A="-2"/>
    </Unit>
    <Unit name="A.s/rad">
      <BaseUnit s="1" A="1" rad="-1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Instance life cycle and mode changes (debug logging)"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Messages with status fmi2Error: bad arguments, illegal calls, invalid parameters"/>
    <Category name="logAll" description="All messages"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="drive_current" valueReference="0" description="Mag-amp net control current (actuator 1); steady armature voltage = magamp_gain * drive_current" causality="input" variability="continuous">
      <Real start="0.038282191439583786" unit="A" displayUnit="mA" min="-10.0" max="10.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="drive_frequency" valueReference="1" description="Electrodynamic-shaker frequency command (actuator 2)" causality="input" variability="continuous">
      <Real start="68.36105614211391" unit="rad/s" displayUnit="cps" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="force_external" valueReference="2" description="External vertical force added to the generator force (a probe excitation); included in force" causality="input" variability="continuous">
      <Real start="0.0" unit="N" displayUnit="lbf"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="z" valueReference="3" description="Vertical displacement Z of the c.g." causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="ft"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="z_front" valueReference="4" description="Front sensor displacement Z - l_front*pitch (+ noise)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="ft"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="z_rear" valueReference="5" description="Rear sensor displacement Z + l_rear*pitch (+ noise)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="ft"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="z_sensor" valueReference="6" description="Summed sensor signal z_front + z_rear (both with their noise) seen by the comparator" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="ft"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="pitch" valueReference="7" description="Pitch angle psi about the c.g." causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="force" valueReference="8" description="Measured drive force: generator F0*sin(theta) + force_external (not the jetavator)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="lbf"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="force_sin" valueReference="9" description="sin(theta) of the force phase (sine-cosine pot, A)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="force_cos" valueReference="10" description="cos(theta), leads the force by 90 deg (reference, B)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="drive_speed" valueReference="11" description="Force-generator speed theta&apos; (tachometer)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="cps"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="acceleration" valueReference="12" description="Vertical acceleration Z&apos;&apos;" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2" displayUnit="g"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="mass" valueReference="13" description="Ground truth vibrating mass M(t)" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg" displayUnit="slug"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="omega_n" valueReference="14" description="Ground truth sqrt(K/M(t))" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="cps"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="motor_time_constant" valueReference="15" description="Drive-motor mechanical time constant Ra*J/K^2" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="drive_current_per_speed" valueReference="16" description="Steady no-load drive_current per rad/s of drive speed, motor_constant/magamp_gain" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="A.s/rad"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="dof" valueReference="17" description="1 = vertical only, 2 = vertical + pitch" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="1" max="2"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="actuator" valueReference="18" description="1 = mag-amp + DC motor + eccentric weights (1963), 2 = electrodynamic shaker" causality="parameter" variability="fixed" initial="exact">
      <Integer start="2" min="1" max="2"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="K" valueReference="19" description="Spring constant Kf + Kr" causality="parameter" variability="fixed" initial="exact">
      <Real start="54289318.926407665" unit="N/m" displayUnit="lbf/ft" min="0.0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="mass_live" valueReference="20" description="Vibrating mass before ignition (default K/(2*pi*10.88)^2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="11617.07694560647" unit="kg" displayUnit="slug" min="0.0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="mass_burnout" valueReference="21" description="Vibrating mass after burnout (default K/(2*pi*16.88)^2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="4826.24952687355" unit="kg" displayUnit="slug" min="0.0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="t_ignition" valueReference="22" description="Ignition time; coefficients are constant before it" causality="parameter" variability="fixed" initial="exact">
      <Real start="2.0" unit="s" min="-1000000.0" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="t_burn" valueReference="23" description="Burning time" causality="parameter" variability="fixed" initial="exact">
      <Real start="60.0" unit="s" min="0.0" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="mass_step" valueReference="24" description="Mass step (signed) at t_mass_step; 0 = off (Fig. 30)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="kg" displayUnit="slug"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="t_mass_step" valueReference="25" description="Time of the mass step" causality="parameter" variability="fixed" initial="exact">
      <Real start="5.0" unit="s"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="damping_live" valueReference="26" description="1-DOF damping C at ignition" causality="parameter" variability="fixed" initial="exact">
      <Real start="9923.853997300326" unit="N.s/m" displayUnit="lbf.s/ft" min="0.0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="damping_burnout" valueReference="27" description="1-DOF damping C at burnout" causality="parameter" variability="fixed" initial="exact">
      <Real start="9923.853997300326" unit="N.s/m" displayUnit="lbf.s/ft" min="0.0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="inertia_pitch_live" valueReference="28" description="2-DOF pitch inertia J at ignition" causality="parameter" variability="fixed" initial="exact">
      <Real start="15713.93002116093" unit="kg.m2" displayUnit="slug.ft2" min="0.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="inertia_pitch_burnout" valueReference="29" description="2-DOF pitch inertia J at burnout" causality="parameter" variability="fixed" initial="exact">
      <Real start="10385.565484218527" unit="kg.m2" displayUnit="slug.ft2" min="0.0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="cf_plus_cr_live" valueReference="30" description="2-DOF vertical damping Cf+Cr at ignition" causality="parameter" variability="fixed" initial="exact">
      <Real start="7296.951468603181" unit="N.s/m" displayUnit="lbf.s/ft" min="0.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="cf_plus_cr_burnout" valueReference="31" description="2-DOF vertical damping Cf+Cr at burnout" causality="parameter" variability="fixed" initial="exact">
      <Real start="16418.140804357157" unit="N.s/m" displayUnit="lbf.s/ft" min="0.0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="lrcr_minus_lfcf_live" valueReference="32" description="2-DOF damping coupling lr*Cr - lf*Cf at ignition" causality="parameter" variability="fixed" initial="exact">
      <Real start="-6672.3324228907495" unit="N.s" displayUnit="lbf.s"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="lrcr_minus_lfcf_burnout" valueReference="33" description="2-DOF damping coupling lr*Cr - lf*Cf at burnout" causality="parameter" variability="fixed" initial="exact">
      <Real start="6672.3324228907495" unit="N.s" displayUnit="lbf.s"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="lrkr_minus_lfkf_live" valueReference="34" description="2-DOF static coupling lr*Kr - lf*Kf at ignition" causality="parameter" variability="fixed" initial="exact">
      <Real start="3113755.1306823497" unit="N" displayUnit="lbf"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="lrkr_minus_lfkf_burnout" valueReference="35" description="2-DOF static coupling lr*Kr - lf*Kf at burnout" causality="parameter" variability="fixed" initial="exact">
      <Real start="6227510.261364699" unit="N" displayUnit="lbf"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="lf2cf_plus_lr2cr_live" valueReference="36" description="2-DOF pitch damping lf^2*Cf + lr^2*Cr at ignition" causality="parameter" variability="fixed" initial="exact">
      <Real start="27116.358966628006" unit="N.m.s/rad" displayUnit="lbf.ft.s/rad" min="0.0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="lf2cf_plus_lr2cr_burnout" valueReference="37" description="2-DOF pitch damping lf^2*Cf + lr^2*Cr at burnout" causality="parameter" variability="fixed" initial="exact">
      <Real start="47155.3482429661" unit="N.m.s/rad" displayUnit="lbf.ft.s/rad" min="0.0"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="k_pitch" valueReference="38" description="2-DOF pitch stiffness lf^2*Kf + lr^2*Kr (constant)" causality="parameter" variability="fixed" initial="exact">
      <Real start="80264422.5412189" unit="N.m/rad" displayUnit="lbf.ft/rad" min="0.0"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="l_front" valueReference="39" description="Front sensor distance ahead of the c.g." causality="parameter" variability="fixed" initial="exact">
      <Real start="1.2192" unit="m" displayUnit="ft" min="0.0" max="100.0"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="l_rear" valueReference="40" description="Rear sensor distance behind the c.g." causality="parameter" variability="fixed" initial="exact">
      <Real start="1.2192" unit="m" displayUnit="ft" min="0.0" max="100.0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="l_jetavator" valueReference="41" description="Jetavator offset lj; its pitching arm is l_rear + l_jetavator" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.3048" unit="m" displayUnit="ft" min="-100.0" max="100.0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="magamp_gain" valueReference="42" description="Mag-amp static gain: armature voltage per control current" causality="parameter" variability="fixed" initial="exact">
      <Real start="3000.0" unit="V/A" min="0.0" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="magamp_time_constant" valueReference="43" description="Mag-amp lag time constant, A2/(s+10)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" unit="s" min="0.0001" max="10.0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="motor_resistance" valueReference="44" description="Armature resistance Ra" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.86" unit="Ohm" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="motor_constant" valueReference="45" description="Motor constant K (back emf V.s/rad = torque N.m/A)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.68" unit="V.s/rad" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="motor_inertia" valueReference="46" description="Effective drive inertia J (default gives Ra*J/K^2 = 0.1 s)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.3281860465116279" unit="kg.m2" displayUnit="slug.ft2" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="motor_damping" valueReference="47" description="Motor viscous friction B" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="N.m.s/rad" displayUnit="lbf.ft.s/rad" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="unbalance" valueReference="48" description="Eccentric-weight effective unbalance m*l (F0 = m*l*omega^2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.08146086459488118" unit="kg.m" displayUnit="slug.ft" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="unbalance_arm" valueReference="49" description="Eccentric lever arm l (eq 70)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.029260800000000003" unit="m" displayUnit="ft" min="0.0" max="10.0"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="shaker_force" valueReference="50" description="Shaker force amplitude F0" causality="parameter" variability="fixed" initial="exact">
      <Real start="916.3336527436629" unit="N" displayUnit="lbf" min="0.0" max="10000000.0"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="shaker_time_constant" valueReference="51" description="Shaker frequency-response time constant" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.01" unit="s" min="0.0001" max="10.0"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="jetavator_waveform" valueReference="52" description="Jetavator force: 0 off, 1 sine, 2 triangle, 3 square" causality="parameter" variability="tunable" initial="exact">
      <Integer start="0" min="0" max="3"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="jetavator_amplitude" valueReference="53" description="Jetavator force amplitude (eq 74)" causality="parameter" variability="tunable" initial="exact">
      <Real start="44482.216152605" unit="N" displayUnit="lbf" min="0.0" max="100000000.0"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="jetavator_frequency" valueReference="54" description="Jetavator frequency omega1" causality="parameter" variability="tunable" initial="exact">
      <Real start="6.283185307179586" unit="rad/s" displayUnit="cps" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="noise_std" valueReference="55" description="RMS of the white noise on each of z_front and z_rear (independent) as sampled at a communication step of noise_reference_step; a sample carries the noise&apos;s mean over its communication interval" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.0" unit="m" displayUnit="in" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="noise_seed" valueReference="56" description="Seed of the sensor noise" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="internal_step" valueReference="57" description="Fixed internal step (RK4 around the exact structural transition)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.001" unit="s" displayUnit="ms" min="1e-7" max="0.01"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="z_start" valueReference="58" description="Initial Z" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m" displayUnit="ft" min="-1.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="pitch_start" valueReference="59" description="Initial pitch (dof = 2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="rad" displayUnit="deg" min="-1.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="drive_speed_start" valueReference="60" description="Initial force-generator speed (both actuators); default the live frequency" causality="parameter" variability="fixed" initial="exact">
      <Real start="68.36105614211391" unit="rad/s" displayUnit="cps" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="burn_profile" valueReference="61" description="Propellant burn: 0 linear, 1 tabulated (burn_table_1..9), 2 progressive preset, 3 regressive preset" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0" max="3"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="burn_table_1" valueReference="62" description="Remaining propellant fraction at 10 % of t_burn (burn_profile = 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.9" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="burn_table_2" valueReference="63" description="Remaining propellant fraction at 20 % of t_burn (burn_profile = 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.8" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="burn_table_3" valueReference="64" description="Remaining propellant fraction at 30 % of t_burn (burn_profile = 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.7" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="burn_table_4" valueReference="65" description="Remaining propellant fraction at 40 % of t_burn (burn_profile = 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.6" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="burn_table_5" valueReference="66" description="Remaining propellant fraction at 50 % of t_burn (burn_profile = 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="burn_table_6" valueReference="67" description="Remaining propellant fraction at 60 % of t_burn (burn_profile = 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.4" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="burn_table_7" valueReference="68" description="Remaining propellant fraction at 70 % of t_burn (burn_profile = 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.3" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="burn_table_8" valueReference="69" description="Remaining propellant fraction at 80 % of t_burn (burn_profile = 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.2" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="burn_table_9" valueReference="70" description="Remaining propellant fraction at 90 % of t_burn (burn_profile = 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="chunk_fraction" valueReference="71" description="Irregular burning: fraction of the propellant mass expelled as a chunk; 0 = off" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="chunk_time" valueReference="72" description="Start of the chunk&apos;s expulsion (inside the burn)" causality="parameter" variability="fixed" initial="exact">
      <Real start="32.0" unit="s"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="chunk_duration" valueReference="73" description="Duration of the chunk&apos;s expulsion (linear mass ramp)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.05" unit="s" displayUnit="ms" min="0.0"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="noise_reference_step" valueReference="74" description="Communication step at which noise_std is the sampled RMS; noise density noise_std*sqrt(noise_reference_step), band 5 kHz" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.001" unit="s" displayUnit="ms" min="0.0001" max="1.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
