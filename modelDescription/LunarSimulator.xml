<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="LunarSimulator" guid="{6c8a7b7b-058b-18b6-4f70-2f69ad77edad}" description="Lunar-landing simulator of NASA (Adams &amp; Goode, 1969): vehicle hanging on a 200-ft cable (5/6 weight support) under a bridge driven by an electrohydraulic drive from the measured cable angle, with the cable&apos;s vibration modes; or the vehicle in free flight" generationTool="skytop fmi2 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="LunarSimulator" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="ft" factor="3.280839895013123"/>
      <DisplayUnit name="in" factor="39.37007874015748"/>
      <DisplayUnit name="mm" factor="1000.0"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="ft/s" factor="3.280839895013123"/>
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
    <Unit name="kg/m">
      <BaseUnit kg="1" m="-1"/>
      <DisplayUnit name="lbm/ft" factor="0.6719689751395069"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
      <DisplayUnit name="lbf" factor="0.2248089430997105"/>
    </Unit>
    <Unit name="N.s">
      <BaseUnit kg="1" m="1" s="-1"/>
      <DisplayUnit name="lbf.s" factor="0.2248089430997105"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="psi" factor="0.00014503773773020924"/>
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
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Instance life cycle and mode changes (debug logging)"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Messages with status fmi2Error: bad arguments, illegal calls, invalid parameters"/>
    <Category name="logAll" description="All messages"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="30.0" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="delta" valueReference="0" description="Pilot control: commanded attitude rate in rad/s (vehicle 1) or control acceleration in rad/s2 (vehicle 2)" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="disturbance_force" valueReference="1" description="External horizontal force on the vehicle (the thrust pulses of Figs 4, 5, 7)" causality="input" variability="continuous">
      <Real start="0.0" unit="N" displayUnit="lbf"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="bridge_acceleration_command" valueReference="2" description="Open-loop bridge acceleration command, integrated into the stroker (Fig. 9)" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s2" displayUnit="ft/s2"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="x" valueReference="3" description="Vehicle position xV = xB + l*phi (free flight: from eq 11)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="ft"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="velocity" valueReference="4" description="Vehicle velocity xV&apos;" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="ft/s"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="theta" valueReference="5" description="Pitch attitude theta" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="theta_rate" valueReference="6" description="Pitch rate theta&apos;" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="x_bridge" valueReference="7" description="Bridge position xB (0 in free flight)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="ft"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="bridge_velocity" valueReference="8" description="Bridge velocity xB&apos;" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="ft/s"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="cable_angle" valueReference="9" description="Cable angle as the bridge&apos;s sensor measures it, phi + sum k_i h_i (the drive&apos;s input)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="pendulum_angle" valueReference="10" description="True pendulum angle phi" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="cable_mode_1" valueReference="11" description="Modal amplitude h1 of the first cable mode (0 if not modelled)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="ft"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="cable_mode_2" valueReference="12" description="Modal amplitude h2 of the second cable mode (0 if not modelled)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="ft"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="drive_force" valueReference="13" description="Hydraulic drive force on the bridge" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="lbf"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="stroker" valueReference="14" description="Pump stroker displacement, in steady bridge speed (eq 7: the command; Appendix A: the lagged, limited position)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="ft/s"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="stroker_gain" valueReference="15" description="Stroker per rad of cable angle, a = 2*pendulum_damping*pendulum_frequency*l (bridge acceleration ~ phi&apos;)" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="m/s" displayUnit="ft/s"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="stroker_integral_gain" valueReference="16" description="Stroker rate per rad of cable angle, b = pendulum_frequency^2*l - T/mV (bridge acceleration ~ phi)" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="m/s2" displayUnit="ft/s2"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="k_phi" valueReference="17" description="Eq (4) force gain per rad equivalent to the ideal drive, mB*b - T" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="N" displayUnit="lbf"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="k_phi_rate" valueReference="18" description="Eq (4) damping gain per rad/s equivalent to the ideal drive, mB*a" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="N.s" displayUnit="lbf.s"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="drive_frequency" valueReference="19" description="Eq (7) drive natural frequency Dm*sqrt(beta/(V*JL))" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="cable_frequency_1" valueReference="20" description="First cable mode k1*a from (B3) (0 if not modelled)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="cable_frequency_2" valueReference="21" description="Second cable mode k2*a from (B3) (0 if not modelled)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="vehicle" valueReference="22" description="1 = lunar vehicle (eq 8/jets, eq 11), 2 = single-axis task of Fig. 12 (theta/delta = 2/s^2)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="1" max="2"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="attitude_system" valueReference="23" description="Vehicle 1: 1 = proportional rate command (eq 8), 2 = on-off jets (8 deg/s2, 30 deg/s)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="1" max="2"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="simulator" valueReference="24" description="0 = free flight (no facility), 1 = bridge with the linear drive (eq 7), 2 = nonlinear hydraulics (Appendix A)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="0" max="2"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="cable_modes" valueReference="25" description="Cable vibration modes modelled (Appendix B); 0 = massless cable, eqs (4)-(5)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0" max="2"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="pendulum_frequency" valueReference="26" description="Bridge-drive design pendulum frequency (the stroker gains follow by the ideal velocity-source rule)" causality="parameter" variability="tunable" initial="exact">
      <Real start="1.57" unit="rad/s" min="0.001" max="100.0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="pendulum_damping" valueReference="27" description="Bridge-drive design damping ratio" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.5" min="0.0" max="10.0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="cable_length" valueReference="28" description="Cable (pendulum) length l, bridge to whiffletree" causality="parameter" variability="fixed" initial="exact">
      <Real start="60.96" unit="m" displayUnit="ft" min="1.0" max="1000.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="vehicle_mass" valueReference="29" description="Vehicle mass mV (default from T = (5/6) mV g = 8340 lb)" causality="parameter" variability="fixed" initial="exact">
      <Real start="4535.893807315567" unit="kg" displayUnit="slug" min="1.0" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="bridge_mass" valueReference="30" description="Bridge mass mB (not in the report: 2 mV)" causality="parameter" variability="fixed" initial="exact">
      <Real start="9071.787614631134" unit="kg" displayUnit="slug" min="1.0" max="10000000.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="cable_support" valueReference="31" description="Fraction of the vehicle weight the cable carries (tension T = support*mV*g)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.8333333333333334" min="0.001" max="1.0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="cable_density" valueReference="32" description="Cable mass per length w&apos;/g (w&apos; = 0.8 lb/ft)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.189571651685362" unit="kg/m" displayUnit="lbm/ft" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="whiffletree_mass" valueReference="33" description="Whiffletree mass m_w" causality="parameter" variability="fixed" initial="exact">
      <Real start="90.48219821067944" unit="kg" displayUnit="slug" min="0.0" max="100000.0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="whiffletree_link" valueReference="34" description="Link d from the whiffletree to the vehicle" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.8288000000000002" unit="m" displayUnit="ft" min="0.001" max="100.0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="cable_damping" valueReference="35" description="Damping ratio of each cable mode ((B6) has none; not in the report)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.02" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="servo_order" valueReference="36" description="Vehicle 2 servo: 0 none, 1 = tau_f/(s+tau_f), 2 = wf^2/(s^2+2*0.7*wf*s+wf^2)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0" max="2"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="servo_frequency" valueReference="37" description="Servo breakpoint tau_f or wf" causality="parameter" variability="fixed" initial="exact">
      <Real start="100.0" unit="rad/s" min="0.01" max="1000.0"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="jet_acceleration" valueReference="38" description="On-off jets: angular acceleration (8 deg/s2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.13962634015954636" unit="rad/s2" min="0.0" max="10.0"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="jet_max_rate" valueReference="39" description="On-off jets: maximum angular rate (30 deg/s)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5235987755982988" unit="rad/s" min="0.0" max="10.0"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="jet_deadband" valueReference="40" description="On-off jets: rate-error deadband (not in the report)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.008726646259971648" unit="rad/s" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="drive_damping" valueReference="41" description="Eq (7) drive damping ratio; sets the leakage coefficient KL (not in the report)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.2" min="0.0" max="10.0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="stroker_time_constant" valueReference="42" description="Appendix A stroker lag (not in the report)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.02" unit="s" displayUnit="ms" min="0.0001" max="10.0"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="stroker_limit" valueReference="43" description="Appendix A stroker displacement limit, in steady bridge speed (not in the report)" causality="parameter" variability="fixed" initial="exact">
      <Real start="9.144" unit="m/s" displayUnit="ft/s" min="0.001" max="1000.0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="relief_pressure" valueReference="44" description="Appendix A relief-valve cracking pressure (not in the report)" causality="parameter" variability="fixed" initial="exact">
      <Real start="20684271.879505083" unit="Pa" displayUnit="psi" min="10000.0" max="1000000000.0"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="internal_step" valueReference="45" description="Fixed RK4 step" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.001" unit="s" displayUnit="ms" min="1e-6" max="0.1"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="theta_start" valueReference="46" description="Initial pitch attitude" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="rad" displayUnit="deg" min="-1.5" max="1.5"/>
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
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
