<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="MassController" guid="{25550bea-fe0e-a124-e84f-0e62efde1623}" description="Resonance mass-measuring controller (NAVWEPS Report 8354): sampling phase comparator with flip-flop and compensation, or continuous phase tracking, M = K/omega^2; or mass by identification on a coupled (pitching) stand (mode 4)" generationTool="skytop fmi2 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="MassController" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="ft" factor="3.280839895013123"/>
      <DisplayUnit name="in" factor="39.37007874015748"/>
      <DisplayUnit name="mm" factor="1000.0"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
      <DisplayUnit name="slug" factor="0.06852176585679176"/>
      <DisplayUnit name="lbm" factor="2.2046226218487757"/>
    </Unit>
    <Unit name="kg/s">
      <BaseUnit kg="1" s="-1"/>
      <DisplayUnit name="slug/s" factor="0.06852176585679176"/>
      <DisplayUnit name="lbm/s" factor="2.2046226218487757"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
      <DisplayUnit name="slug.ft2" factor="0.7375621492772654"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
      <DisplayUnit name="lbf" factor="0.2248089430997105"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
      <DisplayUnit name="lbf/ft" factor="0.06852176585679176"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
      <DisplayUnit name="lbf.ft/rad" factor="0.7375621492772654"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
      <DisplayUnit name="ms" factor="1000.0"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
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
    <Unit name="V">
      <BaseUnit kg="1" m="2" s="-3" A="-1"/>
    </Unit>
    <Unit name="A/V">
      <BaseUnit kg="-1" m="-2" s="3" A="2"/>
      <DisplayUnit name="mA/V" factor="1000.0"/>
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
  <DefaultExperiment startTime="0.0" stopTime="60.0" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="z_sensor" valueReference="0" description="Summed front+rear displacement sensor signal" causality="input" variability="continuous">
      <Real start="0.0" unit="m" displayUnit="in"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="force_sin" valueReference="1" description="sin of the force phase (force = F0 sin theta)" causality="input" variability="continuous">
      <Real start="0.0" min="-1.5" max="1.5"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="force_cos" valueReference="2" description="cos of the force phase (the 90 deg leading reference)" causality="input" variability="continuous">
      <Real start="1.0" min="-1.5" max="1.5"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="drive_speed" valueReference="3" description="Tachometer: actual drive speed" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s" displayUnit="cps"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="enable" valueReference="4" description="true = loop closed; false = drive held at the start frequency" causality="input" variability="discrete">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="z_front" valueReference="5" description="Front displacement sensor, l_front ahead of the c.g. (Z - l_front*pitch)" causality="input" variability="continuous">
      <Real start="0.0" unit="m" displayUnit="ft"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="z_rear" valueReference="6" description="Rear displacement sensor, l_rear behind the c.g. (Z + l_rear*pitch)" causality="input" variability="continuous">
      <Real start="0.0" unit="m" displayUnit="ft"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="force" valueReference="7" description="Measured vertical drive force" causality="input" variability="continuous">
      <Real start="0.0" unit="N" displayUnit="lbf"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="drive_current" valueReference="8" description="Mag-amp net control current (1963 power train)" causality="output" variability="continuous" initial="calculated">
      <Real unit="A" displayUnit="mA"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="drive_frequency" valueReference="9" description="Electrodynamic shaker frequency command" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="cps"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="mass" valueReference="10" description="Measured mass K/omega^2 from the measured drive frequency (eq 52 with pitch_correction)" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg" displayUnit="slug"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="frequency" valueReference="11" description="Measured drive frequency" causality="output" variability="continuous" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="phase_error" valueReference="12" description="Phase error 90 deg - lag of z behind the force (positive below resonance)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="locked" valueReference="13" description="Loop closed, frequency in range and mean |phase error| below lock_phase" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="mode" valueReference="14" description="1 straight sampling, 2 relay with sampling, 3 continuous phase tracking, 4 mass by identification (coupled stand; needs z_front, z_rear, force, probe_force)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="3" min="1" max="4"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="K" valueReference="15" description="Spring constant for M = K/omega^2" causality="parameter" variability="fixed" initial="exact">
      <Real start="54289318.926407665" unit="N/m" displayUnit="lbf/ft" min="0.001" max="10000000000000.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="f_min" valueReference="16" description="Lowest drive frequency (clamp and lock range)" causality="parameter" variability="fixed" initial="exact">
      <Real start="8.0" unit="Hz" min="0.001" max="100000.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="f_max" valueReference="17" description="Highest drive frequency (clamp and lock range)" causality="parameter" variability="fixed" initial="exact">
      <Real start="20.0" unit="Hz" min="0.001" max="100000.0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="f_start" valueReference="18" description="Start frequency: drive frequency while the loop is open" causality="parameter" variability="fixed" initial="exact">
      <Real start="10.88" unit="Hz" min="0.001" max="100000.0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="pulse_amplitude" valueReference="19" description="Mode 1: comparator error-pulse amplitude into the integrator (outer-loop gain)" causality="parameter" variability="fixed" initial="exact">
      <Real start="30.0" unit="V" min="1e-9" max="1000000000.0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="relay_output" valueReference="20" description="Mode 2: flip-flop output amplitude (calibrated: reaches fn earlier than mode 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="9.0" unit="V" min="1e-9" max="1000000000.0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="K1" valueReference="21" description="Integrator gain K1/s" causality="parameter" variability="fixed" initial="exact">
      <Real start="80.0" unit="1/s" min="1e-9" max="1000000000.0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="A1" valueReference="22" description="Preamp gain i4/e3" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.003" unit="A/V" displayUnit="mA/V" min="1e-12" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="preamp_limit" valueReference="23" description="Preamp output limit |i4| (linear range to 50 mA at 16 V, Fig. 8)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.05" unit="A" displayUnit="mA" min="1e-9" max="1000.0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="K4" valueReference="24" description="Tachometer minor-loop gain K4 s(s+1)/(s+2)^2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0108" unit="A.s/rad" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="current_per_speed" valueReference="25" description="Control current per unit steady drive speed (bias and mode-3 current)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.00056" unit="A.s/rad" min="1e-12" max="1000.0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="kp_rel" valueReference="26" description="Mode 3: loop-filter gain per unit start drive frequency, kp = kp_rel*2*pi*f_start [1/s] (about the crossover as a fraction of omega)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.12" min="1e-9" max="1000.0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="ti_cycles" valueReference="27" description="Mode 3: first integral time in drive periods at f_start, ti = ti_cycles/f_start (zero at 1/ti)" causality="parameter" variability="fixed" initial="exact">
      <Real start="5.3" min="0.0001" max="100000000.0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="tii_cycles" valueReference="28" description="Mode 3: second integral time in drive periods at f_start, tii = tii_cycles/f_start (zero at 1/tii)" causality="parameter" variability="fixed" initial="exact">
      <Real start="10.5" min="0.0001" max="100000000.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="speed_kp" valueReference="29" description="Mode 3 with the power train: speed-loop proportional gain on drive_frequency - drive_speed" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0012" unit="A.s/rad" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="speed_ti" valueReference="30" description="Mode 3 with the power train: speed-loop integral time" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" unit="s" min="0.0001" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="lock_phase" valueReference="31" description="Locked when the mean |phase error| is below this" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.785" unit="rad" displayUnit="deg" min="1e-6" max="1.5707963267948966"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="lock_time" valueReference="32" description="Averaging time constant of |phase error| for the locked flag" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5" unit="s" min="0.0001" max="10000.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="preload_on_enable" valueReference="33" description="Modes 1/2: on closing the loop, start the integrator and lead at their steady ramp for the sampled phase error" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="hold_compensation" valueReference="34" description="Modes 1/2, the importer&apos;s hold of drive_current over the next step: 0 none; 1 output half a step ahead (first order); 2 output the predicted mean over the next step (its comparator edges included); 3 as 2 plus the last step&apos;s hold error" causality="parameter" variability="fixed" initial="exact">
      <Integer start="3" min="0" max="3"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="tracking_filter_order" valueReference="35" description="Sections of the tracking high-pass (s/(s+a))^n in the force phase on z_sensor and the references; 0 = off" causality="parameter" variability="fixed" initial="exact">
      <Integer start="3" min="0" max="4"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="tracking_filter_corner" valueReference="36" description="Corner a of the tracking high-pass as a fraction of the drive frequency" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5" min="0.001" max="10.0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="l_front" valueReference="37" description="Front sensor distance ahead of the c.g." causality="parameter" variability="fixed" initial="exact">
      <Real start="1.2192" unit="m" displayUnit="ft" min="0.0" max="100.0"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="l_rear" valueReference="38" description="Rear sensor distance behind the c.g." causality="parameter" variability="fixed" initial="exact">
      <Real start="1.2192" unit="m" displayUnit="ft" min="0.0" max="100.0"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="pitch_correction" valueReference="39" description="Modes 1/3: mass by eq (52) with the coupling term from z_front, z_rear and pitch_inertia, k_pitch, k_coupling; false = K/omega^2" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="pitch_inertia" valueReference="40" description="pitch_correction: pitch inertia J (&gt; 0 when used)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="kg.m2" displayUnit="slug.ft2" min="0.0" max="1000000000000.0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="k_pitch" valueReference="41" description="pitch_correction: pitch stiffness lf^2*Kf + lr^2*Kr" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="N.m/rad" displayUnit="lbf.ft/rad" min="0.0" max="1000000000000000.0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="k_coupling" valueReference="42" description="pitch_correction: static coupling lr*Kr - lf*Kf" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="N" displayUnit="lbf" min="-10000000000000.0" max="10000000000000.0"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="mass_rate" valueReference="43" description="dM/dt: mode 4&apos;s estimate; modes 1-3 the slope of mass over 1.5 s" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg/s" displayUnit="slug/s"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="probe_force" valueReference="44" description="Mode 4: probe tone to add to the stand&apos;s drive (connect to its force_external); 0 in modes 1-3" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="lbf"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="identification_memory" valueReference="45" description="Mode 4: memory of the mass fit (the coupling fit 3x, the rate 5x)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.24" unit="s" min="0.001" max="1000.0"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="probe_frequency_ratio" valueReference="46" description="Mode 4: probe frequency over the drive frequency (|ratio - 1| &gt;= 0.03)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.07" min="0.5" max="2.0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="probe_level" valueReference="47" description="Mode 4: probe amplitude over the measured drive-force amplitude (0 = none: enough on a stand without pitch)" causality="parameter" variability="fixed" initial="exact">
      <Real start="2.0" min="0.0" max="10.0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="resonance_drive" valueReference="48" description="Mode 4: once the estimate is valid, drive at its translational resonance sqrt(K/M) instead of mode 3&apos;s lock (no hunting between the coupled modes; less heave near the crossing)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
