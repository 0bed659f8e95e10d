<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Terrain" guid="{0537234a-477a-f1da-57a2-f03775e92a1b}" description="Ground displacement under the four wheels of a vehicle moving at constant speed (step, bump, washboard, ISO 8608 random road)" author="MarsRover FMU project" version="0.1.0" copyright="MarsRover FMU project" license="MIT" generationTool="Terrain fmu_build 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="Terrain" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="Terrain" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="1" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000"/>
      <DisplayUnit name="in" factor="39.37007874015748"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="km/h" factor="3.6"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="Calls that return fmi2Discard"/>
    <Category name="logStatusError" description="Calls that return fmi2Error (always logged)"/>
    <Category name="logStatusFatal" description="Calls that return fmi2Fatal (always logged)"/>
    <Category name="logCalls" description="Every FMI call by name; fmi2DoStep with its communication point and step size"/>
    <Category name="logAll" description="All of the above"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="speed" valueReference="0" description="Vehicle speed" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="wheelbase" valueReference="1" description="Distance from the front to the rear axle (a + b of the rover)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="1.4478"/>
    </ScalarVariable>
    <ScalarVariable name="x_start" valueReference="2" description="Position of the front axle at the start time" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="profile" valueReference="3" description="Road profile: 1 = flat, 2 = step, 3 = bump, 4 = washboard, 5 = random" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="5" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="height" valueReference="4" description="Step height, bump height or washboard amplitude" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="length" valueReference="5" description="Bump length or washboard wavelength" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="feature_start" valueReference="6" description="Where the step, bump or washboard begins" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="road_class" valueReference="7" description="ISO 8608 road class of the random road: 1 = A, 2 = B, 3 = C, 4 = D, 5 = E, 6 = F, 7 = G, 8 = H" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="8" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="seed" valueReference="8" description="Seed of the random road (the same seed gives the same road)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="tracks" valueReference="9" description="Which wheel tracks carry the profile: 1 = both, 2 = left, 3 = right, 4 = independent" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="4" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="z_rl" valueReference="10" description="Ground displacement under the rear-left wheel, positive up" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="z_rr" valueReference="11" description="Ground displacement under the rear-right wheel, positive up" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="z_fl" valueReference="12" description="Ground displacement under the front-left wheel, positive up" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="z_fr" valueReference="13" description="Ground displacement under the front-right wheel, positive up" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="14" description="Position of the front axle" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="fade_in_length" valueReference="15" description="Random road: the length after x_start over which the road fades in from zero (a smoothstep window, so the road and its slope are zero under all four wheels at the start); 0: no fade. The other profiles are zero before feature_start" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="zdot_rl" valueReference="16" description="Ground rate under the rear-left wheel: the exact time derivative of z_rl (for the rover's zdot_rl)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="zdot_rr" valueReference="17" description="Ground rate under the rear-right wheel: the exact time derivative of z_rr (for the rover's zdot_rr)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="zdot_fl" valueReference="18" description="Ground rate under the front-left wheel: the exact time derivative of z_fl (for the rover's zdot_fl)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="zdot_fr" valueReference="19" description="Ground rate under the front-right wheel: the exact time derivative of z_fr (for the rover's zdot_fr)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="11" dependencies="" dependenciesKind=""/>
      <Unknown index="12" dependencies="" dependenciesKind=""/>
      <Unknown index="13" dependencies="" dependenciesKind=""/>
      <Unknown index="14" dependencies="" dependenciesKind=""/>
      <Unknown index="15" dependencies="" dependenciesKind=""/>
      <Unknown index="17" dependencies="" dependenciesKind=""/>
      <Unknown index="18" dependencies="" dependenciesKind=""/>
      <Unknown index="19" dependencies="" dependenciesKind=""/>
      <Unknown index="20" dependencies="" dependenciesKind=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="11" dependencies="2 3 4 5 6 7 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="12" dependencies="2 3 4 5 6 7 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="13" dependencies="3 4 5 6 7 10" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="14" dependencies="3 4 5 6 7 10" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="15" dependencies="3" dependenciesKind="constant"/>
      <Unknown index="17" dependencies="1 2 3 4 5 6 7 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="18" dependencies="1 2 3 4 5 6 7 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="19" dependencies="1 3 4 5 6 7 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="20" dependencies="1 3 4 5 6 7 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
