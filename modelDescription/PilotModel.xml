<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="PilotModel" guid="{8989b0d2-e895-6d38-0a6f-079728265847}" description="Human-operator model of Adams &amp; Goode (NASA 1969): the multi-loop translation pilot of Fig. 2 (outer position loop with pitch-command limit over the inner attitude loop) or the single-loop attitude pilot of Fig. 12" generationTool="skytop fmi2 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="PilotModel" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="ft" factor="3.280839895013123"/>
      <DisplayUnit name="in" factor="39.37007874015748"/>
      <DisplayUnit name="mm" factor="1000.0"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
      <DisplayUnit name="ms" factor="1000.0"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/m">
      <BaseUnit m="-1" rad="1"/>
      <DisplayUnit name="rad/ft" factor="0.3048"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="rpm" factor="9.549296585513721"/>
      <DisplayUnit name="cps" factor="0.15915494309189535"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Instance life cycle and mode changes (debug logging)"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Messages with status fmi2Error: bad arguments, illegal calls, invalid parameters"/>
    <Category name="logAll" description="All messages"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="60.0" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="x_command" valueReference="0" description="Commanded vehicle position (task 1); held over a step, a change is a step" causality="input" variability="continuous">
      <Real start="0.0" unit="m" displayUnit="ft"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="x" valueReference="1" description="Vehicle position (task 1), linear over a step from its previous value" causality="input" variability="continuous">
      <Real start="0.0" unit="m" displayUnit="ft"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="theta" valueReference="2" description="Vehicle pitch attitude, linear over a step from its previous value" causality="input" variability="continuous">
      <Real start="0.0" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="theta_command" valueReference="3" description="Commanded attitude (task 2); held over a step, a change is a step" causality="input" variability="continuous">
      <Real start="0.0" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="delta" valueReference="4" description="Pilot control: commanded attitude rate [rad/s] for the vehicle of eq (8), control acceleration [rad/s2] for the 2/s2 task" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="theta_demand" valueReference="5" description="Outer loop&apos;s attitude command limited to +-pitch_limit (task 1); theta_command (task 2)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="task" valueReference="6" description="1 = multi-loop translation task (Fig. 2), 2 = single-loop attitude task (Fig. 12)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="1" max="2"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="inner_gain" valueReference="7" description="Inner pilot gain K of eq (9), delta = K(1+T s)/(s+p)^2 (theta_demand - theta) [1/s3]" causality="parameter" variability="fixed" initial="exact">
      <Real start="95.5" min="0.0" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="inner_lead" valueReference="8" description="Inner pilot lead T of eq (9)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.415" unit="s" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="inner_pole" valueReference="9" description="Inner pilot double pole p of eq (9)" causality="parameter" variability="fixed" initial="exact">
      <Real start="6.0" unit="rad/s" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="outer_gain" valueReference="10" description="Outer pilot gain Kx, theta_demand = Kx(1+Tx s)/(1+Tl s)(x_command - x)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.03280839895013123" unit="rad/m" displayUnit="rad/ft" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="outer_lead" valueReference="11" description="Outer pilot lead Tx" causality="parameter" variability="fixed" initial="exact">
      <Real start="8.97" unit="s" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="outer_lag" valueReference="12" description="Outer pilot lag Tl (0 = the pure lead)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="s" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="pitch_limit" valueReference="13" description="Limit of theta_demand (40 deg initial study, 10 deg iterated study)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.6981317007977318" unit="rad" displayUnit="deg" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="single_gain" valueReference="14" description="Single-loop pilot gain K of Fig. 12, delta = K(1+T s)/(s+p)^2 (theta_command - theta) [1/s4]" causality="parameter" variability="fixed" initial="exact">
      <Real start="56.0" min="0.0" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="single_lead" valueReference="15" description="Single-loop pilot lead T of Fig. 12" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.35" unit="s" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="single_pole" valueReference="16" description="Single-loop pilot double pole p of Fig. 12" causality="parameter" variability="fixed" initial="exact">
      <Real start="7.0" unit="rad/s" min="0.0" max="10000.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5"/>
      <Unknown index="6"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5"/>
      <Unknown index="6"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
