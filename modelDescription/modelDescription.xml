<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="MarsRover" guid="{4467edf6-9b7a-5e26-b6f7-5f0a30edc27f}" description="Ride dynamics (vertical, roll, pitch) of RPI's 0.4-scale Mars Roving Vehicle on four elastic wheels (Ryder, 1973)" author="MarsRover FMU project" version="0.1.0" copyright="MarsRover FMU project" license="MIT" generationTool="MarsRover fmu_build 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="6">
  <ModelExchange modelIdentifier="MarsRover" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="MarsRover" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="1" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="kg">
      <BaseUnit kg="1"/>
      <DisplayUnit name="slug" factor="0.06852176585679176"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
      <DisplayUnit name="slug.ft2" factor="0.7375621492772654"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="ft" factor="3.280839895013123"/>
      <DisplayUnit name="in" factor="39.37007874015748"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="ft/s" factor="3.280839895013123"/>
      <DisplayUnit name="in/s" factor="39.37007874015748"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
      <DisplayUnit name="ft/s2" factor="3.280839895013123"/>
      <DisplayUnit name="g_n" factor="0.10197162129779283"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
      <DisplayUnit name="ms" factor="1000"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
      <DisplayUnit name="lbf" factor="0.2248089430997105"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
      <DisplayUnit name="lbf.ft" factor="0.7375621492772654"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
      <DisplayUnit name="lbf/ft" factor="0.06852176585679176"/>
      <DisplayUnit name="lbf/in" factor="0.0057101471547326465"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
      <DisplayUnit name="lbf.s/ft" factor="0.06852176585679176"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
      <DisplayUnit name="deg/s2" factor="57.29577951308232"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
      <DisplayUnit name="cps" factor="1"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
      <DisplayUnit name="%" factor="100"/>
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
    <ScalarVariable name="m_r" valueReference="0" description="Sprung (rolling) mass" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" displayUnit="slug" start="22.18273246455367"/>
    </ScalarVariable>
    <ScalarVariable name="I_xx" valueReference="1" description="Roll inertia about the roll axis" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" displayUnit="slug.ft2" start="5.057200947276123"/>
    </ScalarVariable>
    <ScalarVariable name="I_zz" valueReference="2" description="Pitch inertia about the pitch axis" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" displayUnit="slug.ft2" start="9.043305715370439"/>
    </ScalarVariable>
    <ScalarVariable name="a" valueReference="3" description="c.g. to rear axle (the rear axle is behind the c.g.)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="in" start="0.56515"/>
    </ScalarVariable>
    <ScalarVariable name="b" valueReference="4" description="c.g. to front axle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="in" start="0.88265"/>
    </ScalarVariable>
    <ScalarVariable name="l_1" valueReference="5" description="c.g. to the rear-right wheel, lateral" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="in" start="0.5334"/>
    </ScalarVariable>
    <ScalarVariable name="l_2" valueReference="6" description="c.g. to the rear-left wheel, lateral" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="in" start="0.5842"/>
    </ScalarVariable>
    <ScalarVariable name="h" valueReference="7" description="c.g. height above the roll and pitch axes" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="in" start="0.254"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="8" description="Gravity (default: the thesis's w_r/m_r = 49 lbf / 1.52 slug)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="9.825789473684212"/>
    </ScalarVariable>
    <ScalarVariable name="k_r" valueReference="9" description="Rear wheel rate, per wheel" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N/m" displayUnit="lbf/ft" start="4348.983075287496"/>
    </ScalarVariable>
    <ScalarVariable name="k_f" valueReference="10" description="Front wheel rate, per wheel" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N/m" displayUnit="lbf/ft" start="4348.983075287496"/>
    </ScalarVariable>
    <ScalarVariable name="c_r" valueReference="11" description="Rear wheel damping, per wheel" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.s/m" displayUnit="lbf.s/ft" start="29.187805874412724"/>
    </ScalarVariable>
    <ScalarVariable name="c_f" valueReference="12" description="Front wheel damping, per wheel" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.s/m" displayUnit="lbf.s/ft" start="29.187805874412724"/>
    </ScalarVariable>
    <ScalarVariable name="k_2" valueReference="13" description="Front mount spring (front_mount = compliant only)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N/m" displayUnit="lbf/ft" start="40000"/>
    </ScalarVariable>
    <ScalarVariable name="c_2" valueReference="14" description="Front mount damper (front_mount = compliant only)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.s/m" displayUnit="lbf.s/ft" start="200"/>
    </ScalarVariable>
    <ScalarVariable name="front_mount" valueReference="15" description="Front axle joint: 1 = pinned, 2 = compliant" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="coupling" valueReference="16" description="Roll-pitch coupling of the equations of motion: 1 = thesis, 2 = full" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="solver" valueReference="17" description="Integration scheme: 1 = exact, 2 = euler" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="solver_step" valueReference="18" description="Internal step of the euler solver (DYNAMO's DT)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="y_0" valueReference="19" description="Initial vertical displacement of the c.g." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="ft" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_x_0" valueReference="20" description="Initial roll angle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_z_0" valueReference="21" description="Initial pitch angle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y_dot_0" valueReference="22" description="Initial vertical velocity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_x_dot_0" valueReference="23" description="Initial roll rate" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_z_dot_0" valueReference="24" description="Initial pitch rate" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="z_rl" valueReference="25" description="Ground displacement under the rear-left wheel, positive up" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="z_rr" valueReference="26" description="Ground displacement under the rear-right wheel, positive up" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="z_fl" valueReference="27" description="Ground displacement under the front-left wheel, positive up" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="z_fr" valueReference="28" description="Ground displacement under the front-right wheel, positive up" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="F_y" valueReference="29" description="External vertical force on the sprung mass, positive up" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="M_x" valueReference="30" description="External roll moment (positive: right side down)" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="M_z" valueReference="31" description="External pitch moment (positive: nose up)" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="32" description="Vertical displacement of the c.g. from static equilibrium, positive up" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y_dot" valueReference="33" description="Vertical velocity of the c.g." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="y_ddot" valueReference="34" description="Vertical acceleration of the c.g." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="theta_x" valueReference="35" description="Roll angle, positive right side down" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta_x_dot" valueReference="36" description="Roll rate" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="theta_x_ddot" valueReference="37" description="Roll acceleration" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="theta_z" valueReference="38" description="Pitch angle, positive nose up" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta_z_dot" valueReference="39" description="Pitch rate" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="theta_z_ddot" valueReference="40" description="Pitch acceleration" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="y_a" valueReference="41" description="Front axle pin displacement (y + b theta_z when pinned)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="F_rl" valueReference="42" description="Dynamic force of the rear-left wheel on the body, positive up" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="F_rr" valueReference="43" description="Dynamic force of the rear-right wheel on the body, positive up" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="F_fl" valueReference="44" description="Dynamic force of the front-left wheel on the body, positive up" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="F_fr" valueReference="45" description="Dynamic force of the front-right wheel on the body, positive up" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="N_rl" valueReference="46" description="Total load of the rear-left wheel: static share plus dynamic force" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="N_rr" valueReference="47" description="Total load of the rear-right wheel: static share plus dynamic force" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="N_fl" valueReference="48" description="Total load of the front-left wheel: static share plus dynamic force" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="N_fr" valueReference="49" description="Total load of the front-right wheel: static share plus dynamic force" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="lift_off" valueReference="50" description="Bilateral: true while any wheel load is below zero (the linear model goes on as if the wheel pulled); unilateral: true while any support is off the ground" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="f_1" valueReference="51" description="Undamped natural frequency of the lowest vibration mode" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <ScalarVariable name="f_2" valueReference="52" description="Undamped natural frequency of the second vibration mode" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <ScalarVariable name="f_3" valueReference="53" description="Undamped natural frequency of the highest vibration mode" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <ScalarVariable name="zeta_1" valueReference="54" description="Damping ratio of the mode of f_1" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="zeta_2" valueReference="55" description="Damping ratio of the mode of f_2" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="zeta_3" valueReference="56" description="Damping ratio of the mode of f_3" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="contact" valueReference="57" description="Wheel-ground contact law: 1 = bilateral, 2 = unilateral" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="contact_rl" valueReference="58" description="True while the rear-left wheel is on the ground (always true when bilateral)" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="contact_rr" valueReference="59" description="True while the rear-right wheel is on the ground (always true when bilateral)" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="contact_f" valueReference="60" description="True while the front pair is on the ground (always true when bilateral)" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="zdot_rl" valueReference="61" description="Ground rate under the rear-left wheel: the slope of z_rl over the coming step (as fmi2SetRealInputDerivatives of z_rl), so the ground is linear over the step instead of held; at an instant it enters the accelerations, wheel forces and contact switching, not the positions and velocities" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="zdot_rr" valueReference="62" description="Ground rate under the rear-right wheel: the slope of z_rr over the coming step (as fmi2SetRealInputDerivatives of z_rr), so the ground is linear over the step instead of held; at an instant it enters the accelerations, wheel forces and contact switching, not the positions and velocities" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="zdot_fl" valueReference="63" description="Ground rate under the front-left wheel: the slope of z_fl over the coming step (as fmi2SetRealInputDerivatives of z_fl), so the ground is linear over the step instead of held; at an instant it enters the accelerations, wheel forces and contact switching, not the positions and velocities" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="zdot_fr" valueReference="64" description="Ground rate under the front-right wheel: the slope of z_fr over the coming step (as fmi2SetRealInputDerivatives of z_fr), so the ground is linear over the step instead of held; at an instant it enters the accelerations, wheel forces and contact switching, not the positions and velocities" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="s_y_dot" valueReference="65" description="Model-exchange state: y_dot less the dampers' response to the ground displacement (M^-1 C_w u of the supports on the ground); an ideal ground step leaves it unchanged, so the dampers' impulse appears in y_dot" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="s_theta_x_dot" valueReference="66" description="Model-exchange state: theta_x_dot less the dampers' response to the ground displacement" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="s_theta_z_dot" valueReference="67" description="Model-exchange state: theta_z_dot less the dampers' response to the ground displacement" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="s_y_a" valueReference="68" description="Model-exchange state: the compliant mount's axle pin y_a less its damper's response to the front ground displacement (inert, zero, when pinned)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="der(y)" valueReference="69" description="Rate of the state y (equals y_dot)" causality="local" variability="continuous" initial="calculated">
      <Real derivative="33" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="der(theta_x)" valueReference="70" description="Rate of the state theta_x (equals theta_x_dot)" causality="local" variability="continuous" initial="calculated">
      <Real derivative="36" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="der(theta_z)" valueReference="71" description="Rate of the state theta_z (equals theta_z_dot)" causality="local" variability="continuous" initial="calculated">
      <Real derivative="39" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="der(s_y_dot)" valueReference="72" description="Rate of the state s_y_dot" causality="local" variability="continuous" initial="calculated">
      <Real derivative="66" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="der(s_theta_x_dot)" valueReference="73" description="Rate of the state s_theta_x_dot" causality="local" variability="continuous" initial="calculated">
      <Real derivative="67" unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="der(s_theta_z_dot)" valueReference="74" description="Rate of the state s_theta_z_dot" causality="local" variability="continuous" initial="calculated">
      <Real derivative="68" unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="der(s_y_a)" valueReference="75" description="Rate of the state s_y_a" causality="local" variability="continuous" initial="calculated">
      <Real derivative="69" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="switch_spring_rl" valueReference="76" description="Event indicator (unilateral contact): the rear-left wheel's spring load, its static share less its spring rate times its compression from static; the wheel is on the ground while this and switch_load_rl are both positive (constant 1 when bilateral)" causality="local" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="switch_load_rl" valueReference="77" description="Event indicator (unilateral contact): the rear-left wheel's total load, spring and damper; the wheel is on the ground while this and switch_spring_rl are both positive (constant 1 when bilateral)" causality="local" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="switch_spring_rr" valueReference="78" description="Event indicator (unilateral contact): the rear-right wheel's spring load, its static share less its spring rate times its compression from static; the wheel is on the ground while this and switch_load_rr are both positive (constant 1 when bilateral)" causality="local" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="switch_load_rr" valueReference="79" description="Event indicator (unilateral contact): the rear-right wheel's total load, spring and damper; the wheel is on the ground while this and switch_spring_rr are both positive (constant 1 when bilateral)" causality="local" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="switch_spring_f" valueReference="80" description="Event indicator (unilateral contact): the front pair's spring load (both front wheels, through the axle pin), its static share less its spring rate times its compression from static; the pair is on the ground while this and switch_load_f are both positive (constant 1 when bilateral)" causality="local" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="switch_load_f" valueReference="81" description="Event indicator (unilateral contact): the front pair's total load, spring and damper; the pair is on the ground while this and switch_spring_f are both positive (constant 1 when bilateral)" causality="local" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="33" dependencies="" dependenciesKind=""/>
      <Unknown index="34" dependencies="26 27 28 29 66" dependenciesKind="tunable tunable tunable tunable constant"/>
      <Unknown index="35" dependencies="26 27 28 29 30 33 36 39 62 63 64 65 66 67 68 69" dependenciesKind="tunable tunable tunable tunable fixed tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
      <Unknown index="36" dependencies="" dependenciesKind=""/>
      <Unknown index="37" dependencies="26 27 67" dependenciesKind="tunable tunable constant"/>
      <Unknown index="38" dependencies="26 27 28 29 31 33 36 39 62 63 66 67 68" dependenciesKind="tunable tunable tunable tunable fixed tunable tunable tunable tunable tunable tunable tunable tunable"/>
      <Unknown index="39" dependencies="" dependenciesKind=""/>
      <Unknown index="40" dependencies="26 27 28 29 68" dependenciesKind="tunable tunable tunable tunable constant"/>
      <Unknown index="41" dependencies="26 27 28 29 32 33 36 39 62 63 64 65 66 67 68 69" dependenciesKind="tunable tunable tunable tunable fixed tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
      <Unknown index="42" dependencies="28 29 33 39 69" dependenciesKind="tunable tunable constant fixed constant"/>
      <Unknown index="43" dependencies="26 27 28 29 33 36 39 62 66 67 68" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
      <Unknown index="44" dependencies="26 27 28 29 33 36 39 63 66 67 68" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
      <Unknown index="45" dependencies="26 27 28 29 33 39 64 65 66 68 69" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
      <Unknown index="46" dependencies="26 27 28 29 33 39 64 65 66 68 69" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
      <Unknown index="47" dependencies="26 27 28 29 33 36 39 62 66 67 68" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
      <Unknown index="48" dependencies="26 27 28 29 33 36 39 63 66 67 68" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
      <Unknown index="49" dependencies="26 27 28 29 33 39 64 65 66 68 69" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
      <Unknown index="50" dependencies="26 27 28 29 33 39 64 65 66 68 69" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
      <Unknown index="51" dependencies="26 27 28 29 33 36 39 62 63 64 65 66 67 68 69" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="59" dependencies="26 27 28 29 33 36 39 62 66 67 68" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="60" dependencies="26 27 28 29 33 36 39 63 66 67 68" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="61" dependencies="26 27 28 29 33 39 64 65 66 68 69" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </Outputs>
    <Derivatives>
      <Unknown index="70" dependencies="26 27 28 29 66" dependenciesKind="tunable tunable tunable tunable constant"/>
      <Unknown index="71" dependencies="26 27 67" dependenciesKind="tunable tunable constant"/>
      <Unknown index="72" dependencies="26 27 28 29 68" dependenciesKind="tunable tunable tunable tunable constant"/>
      <Unknown index="73" dependencies="26 27 28 29 30 33 36 39 66 67 68 69" dependenciesKind="tunable tunable tunable tunable fixed tunable tunable tunable tunable tunable tunable tunable"/>
      <Unknown index="74" dependencies="26 27 28 29 31 33 36 39 66 67 68" dependenciesKind="tunable tunable tunable tunable fixed tunable tunable tunable tunable tunable tunable"/>
      <Unknown index="75" dependencies="26 27 28 29 32 33 36 39 66 67 68 69" dependenciesKind="tunable tunable tunable tunable fixed tunable tunable tunable tunable tunable tunable tunable"/>
      <Unknown index="76" dependencies="26 27 28 29 33 39 66 68 69" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="33" dependencies="20" dependenciesKind="constant"/>
      <Unknown index="34" dependencies="23" dependenciesKind="constant"/>
      <Unknown index="35" dependencies="1 4 5 6 7 10 11 12 13 14 15 16 20 21 22 23 24 25 26 27 28 29 30 62 63 64 65" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="36" dependencies="21" dependenciesKind="constant"/>
      <Unknown index="37" dependencies="24" dependenciesKind="constant"/>
      <Unknown index="38" dependencies="1 2 4 6 7 8 9 10 12 17 20 21 22 23 24 25 26 27 31 62 63" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="39" dependencies="22" dependenciesKind="constant"/>
      <Unknown index="40" dependencies="25" dependenciesKind="constant"/>
      <Unknown index="41" dependencies="1 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 20 21 22 23 24 25 26 27 28 29 32 62 63 64 65" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="42" dependencies="5 11 14 16 20 22 28 29" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="43" dependencies="4 7 10 12 20 21 22 23 24 25 26 62" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="44" dependencies="4 6 10 12 20 21 22 23 24 25 27 63" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="45" dependencies="5 11 13 14 15 16 20 22 23 25 28 29 64 65" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="46" dependencies="5 11 13 14 15 16 20 22 23 25 28 29 64 65" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="47" dependencies="1 4 5 6 7 9 10 12 20 21 22 23 24 25 26 62" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="48" dependencies="1 4 5 6 7 9 10 12 20 21 22 23 24 25 27 63" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="49" dependencies="1 4 5 9 11 13 14 15 16 20 22 23 25 28 29 64 65" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="50" dependencies="1 4 5 9 11 13 14 15 16 20 22 23 25 28 29 64 65" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="51" dependencies="1 4 5 6 7 9 10 11 12 13 14 15 16 20 21 22 23 24 25 26 27 28 29 62 63 64 65" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="52" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="53" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="54" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="55" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="56" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="57" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="59" dependencies="1 4 5 6 7 9 10 12 20 21 22 23 24 25 26 62" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="60" dependencies="1 4 5 6 7 9 10 12 20 21 22 23 24 25 27 63" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="61" dependencies="1 4 5 9 11 13 14 15 16 20 22 23 25 28 29 64 65" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="66" dependencies="1 12 13 15 16 20 21 22 23 26 27 28 29" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="67" dependencies="2 6 7 12 20 21 24 26 27" dependenciesKind="dependent dependent dependent dependent dependent dependent constant dependent dependent"/>
      <Unknown index="68" dependencies="3 4 5 12 13 15 16 20 21 22 25 26 27 28 29" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="69" dependencies="5 11 13 14 15 16 20 22 28 29" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="70" dependencies="23" dependenciesKind="constant"/>
      <Unknown index="71" dependencies="24" dependenciesKind="constant"/>
      <Unknown index="72" dependencies="25" dependenciesKind="constant"/>
      <Unknown index="73" dependencies="1 4 5 6 7 10 11 12 13 14 15 16 20 21 22 23 24 25 26 27 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="74" dependencies="1 2 4 6 7 8 9 10 12 17 20 21 22 23 24 25 26 27 31" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="75" dependencies="1 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 20 21 22 23 24 25 26 27 28 29 32" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="76" dependencies="5 13 15 16 20 22 23 25" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
