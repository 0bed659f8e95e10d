<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Terrain" instantiationToken="{b8044d1e-d08c-ee7a-3c3d-645c5f79013b}" description="Ground displacement under the four wheels of a vehicle moving at constant speed (step, bump, washboard, ISO 8608 random road)" author="MarsRover FMU project" version="0.1.0" copyright="MarsRover FMU project" license="MIT" generationTool="Terrain fmu_build 0.1.0" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="Terrain" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" needsCompletedIntegratorStep="false"/>
  <CoSimulation modelIdentifier="Terrain" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="1" hasEventMode="true" mightReturnEarlyFromDoStep="false" providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false"/>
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
  <TypeDefinitions>
    <EnumerationType name="Profile">
      <Item name="flat" value="1" description="Level ground"/>
      <Item name="step" value="2" description="A step of height at feature_start"/>
      <Item name="bump" value="3" description="A half-sine bump of height and length from feature_start"/>
      <Item name="washboard" value="4" description="A sinusoid of amplitude height and wavelength length from feature_start"/>
      <Item name="random" value="5" description="A random road of ISO 8608 class road_class from seed"/>
    </EnumerationType>
    <EnumerationType name="RoadClass">
      <Item name="A" value="1" description="ISO 8608 class A, Gd(0.1/m) = 16e-6 m^3"/>
      <Item name="B" value="2" description="ISO 8608 class B, 64e-6 m^3"/>
      <Item name="C" value="3" description="ISO 8608 class C, 256e-6 m^3"/>
      <Item name="D" value="4" description="ISO 8608 class D, 1024e-6 m^3"/>
      <Item name="E" value="5" description="ISO 8608 class E, 4096e-6 m^3"/>
      <Item name="F" value="6" description="ISO 8608 class F, 16384e-6 m^3"/>
      <Item name="G" value="7" description="ISO 8608 class G, 65536e-6 m^3"/>
      <Item name="H" value="8" description="ISO 8608 class H, 262144e-6 m^3"/>
    </EnumerationType>
    <EnumerationType name="Tracks">
      <Item name="both" value="1" description="Both tracks see the profile"/>
      <Item name="left" value="2" description="Only the left track"/>
      <Item name="right" value="3" description="Only the right track"/>
      <Item name="independent" value="4" description="Random road: independent left and right realisations"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Calls that return fmi3Warning"/>
    <Category name="logStatusDiscard" description="Calls that return fmi3Discard"/>
    <Category name="logStatusError" description="Calls that return fmi3Error (always logged)"/>
    <Category name="logStatusFatal" description="Calls that return fmi3Fatal (always logged)"/>
    <Category name="logCalls" description="Every FMI call by name; fmi3DoStep with its communication point and step size"/>
    <Category name="logAll" description="All of the above"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="20" description="Simulation time" causality="independent" variability="continuous"/>
    <Float64 name="speed" valueReference="0" description="Vehicle speed" causality="parameter" variability="fixed" initial="exact" unit="m/s" start="1"/>
    <Float64 name="wheelbase" valueReference="1" description="Distance from the front to the rear axle (a + b of the rover)" causality="parameter" variability="fixed" initial="exact" unit="m" start="1.4478"/>
    <Float64 name="x_start" valueReference="2" description="Position of the front axle at the start time" causality="parameter" variability="fixed" initial="exact" unit="m" start="0"/>
    <Enumeration name="profile" valueReference="3" description="Road profile" causality="parameter" variability="fixed" initial="exact" declaredType="Profile" start="3"/>
    <Float64 name="height" valueReference="4" description="Step height, bump height or washboard amplitude" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.02"/>
    <Float64 name="length" valueReference="5" description="Bump length or washboard wavelength" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.3"/>
    <Float64 name="feature_start" valueReference="6" description="Where the step, bump or washboard begins" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.5"/>
    <Enumeration name="road_class" valueReference="7" description="ISO 8608 road class of the random road" causality="parameter" variability="fixed" initial="exact" declaredType="RoadClass" start="3"/>
    <Int32 name="seed" valueReference="8" description="Seed of the random road (the same seed gives the same road)" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <Enumeration name="tracks" valueReference="9" description="Which wheel tracks carry the profile" causality="parameter" variability="fixed" initial="exact" declaredType="Tracks" start="1"/>
    <Float64 name="z_rl" valueReference="10" description="Ground displacement under the rear-left wheel, positive up" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="z_rr" valueReference="11" description="Ground displacement under the rear-right wheel, positive up" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="z_fl" valueReference="12" description="Ground displacement under the front-left wheel, positive up" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="z_fr" valueReference="13" description="Ground displacement under the front-right wheel, positive up" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="x" valueReference="14" description="Position of the front axle" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="fade_in_length" valueReference="15" description="Random road: the length after x_start over which the road fades in from zero (a smoothstep window, so the road and its slope are zero under all four wheels at the start); 0: no fade. The other profiles are zero before feature_start" causality="parameter" variability="fixed" initial="exact" unit="m" start="3"/>
    <Float64 name="zdot_rl" valueReference="16" description="Ground rate under the rear-left wheel: the exact time derivative of z_rl (for the rover's zdot_rl)" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="zdot_rr" valueReference="17" description="Ground rate under the rear-right wheel: the exact time derivative of z_rr (for the rover's zdot_rr)" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="zdot_fl" valueReference="18" description="Ground rate under the front-left wheel: the exact time derivative of z_fl (for the rover's zdot_fl)" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="zdot_fr" valueReference="19" description="Ground rate under the front-right wheel: the exact time derivative of z_fr (for the rover's zdot_fr)" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies="20" dependenciesKind="dependent"/>
    <Output valueReference="11" dependencies="20" dependenciesKind="dependent"/>
    <Output valueReference="12" dependencies="20" dependenciesKind="dependent"/>
    <Output valueReference="13" dependencies="20" dependenciesKind="dependent"/>
    <Output valueReference="14" dependencies="20" dependenciesKind="dependent"/>
    <Output valueReference="16" dependencies="20" dependenciesKind="dependent"/>
    <Output valueReference="17" dependencies="20" dependenciesKind="dependent"/>
    <Output valueReference="18" dependencies="20" dependenciesKind="dependent"/>
    <Output valueReference="19" dependencies="20" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="10" dependencies="1 2 3 4 5 6 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="11" dependencies="1 2 3 4 5 6 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="12" dependencies="2 3 4 5 6 9" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="13" dependencies="2 3 4 5 6 9" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="14" dependencies="2" dependenciesKind="constant"/>
    <InitialUnknown valueReference="16" dependencies="0 1 2 3 4 5 6 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="17" dependencies="0 1 2 3 4 5 6 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="18" dependencies="0 2 3 4 5 6 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="19" dependencies="0 2 3 4 5 6 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
  </ModelStructure>
</fmiModelDescription>
