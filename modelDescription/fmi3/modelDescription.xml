<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="MarsRover" instantiationToken="{d08a0d10-212f-5af5-89ef-0868637759a2}" description="Ride dynamics (vertical, roll, pitch) of RPI's 0.4-scale Mars Roving Vehicle on four elastic wheels (Ryder, 1973)" author="MarsRover FMU project" version="0.1.0" copyright="MarsRover FMU project" license="MIT" generationTool="MarsRover fmu_build 0.1.0" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="MarsRover" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" needsCompletedIntegratorStep="false"/>
  <CoSimulation modelIdentifier="MarsRover" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="1" hasEventMode="true" mightReturnEarlyFromDoStep="true" providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false"/>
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
  <TypeDefinitions>
    <EnumerationType name="FrontMount">
      <Item name="pinned" value="1" description="Front axle pin-jointed to the frame (the thesis model)"/>
      <Item name="compliant" value="2" description="Spring k_2 and damper c_2 between frame and axle (Appendix B)"/>
    </EnumerationType>
    <EnumerationType name="Coupling">
      <Item name="thesis" value="1" description="Equations (15) of the thesis: no roll-pitch cross terms"/>
      <Item name="full" value="2" description="Consistent four-wheel geometry with the rear pair's roll-pitch coupling"/>
    </EnumerationType>
    <EnumerationType name="Solver">
      <Item name="exact" value="1" description="Exact discrete map (matrix exponential), any step size"/>
      <Item name="euler" value="2" description="DYNAMO's forward Euler at solver_step (reproduces the thesis)"/>
    </EnumerationType>
    <EnumerationType name="Contact">
      <Item name="bilateral" value="1" description="The thesis's linear wheels: a wheel whose load would fall below zero pulls at the ground"/>
      <Item name="unilateral" value="2" description="Wheels push and never pull: a support leaves the ground when its load reaches zero and touches down again"/>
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
    <Float64 name="time" valueReference="82" description="Simulation time" causality="independent" variability="continuous"/>
    <Float64 name="m_r" valueReference="0" description="Sprung (rolling) mass" causality="parameter" variability="fixed" initial="exact" unit="kg" displayUnit="slug" start="22.18273246455367"/>
    <Float64 name="I_xx" valueReference="1" description="Roll inertia about the roll axis" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" displayUnit="slug.ft2" start="5.057200947276123"/>
    <Float64 name="I_zz" valueReference="2" description="Pitch inertia about the pitch axis" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" displayUnit="slug.ft2" start="9.043305715370439"/>
    <Float64 name="a" valueReference="3" description="c.g. to rear axle (the rear axle is behind the c.g.)" causality="parameter" variability="fixed" initial="exact" unit="m" displayUnit="in" start="0.56515"/>
    <Float64 name="b" valueReference="4" description="c.g. to front axle" causality="parameter" variability="fixed" initial="exact" unit="m" displayUnit="in" start="0.88265"/>
    <Float64 name="l_1" valueReference="5" description="c.g. to the rear-right wheel, lateral" causality="parameter" variability="fixed" initial="exact" unit="m" displayUnit="in" start="0.5334"/>
    <Float64 name="l_2" valueReference="6" description="c.g. to the rear-left wheel, lateral" causality="parameter" variability="fixed" initial="exact" unit="m" displayUnit="in" start="0.5842"/>
    <Float64 name="h" valueReference="7" description="c.g. height above the roll and pitch axes" causality="parameter" variability="fixed" initial="exact" unit="m" displayUnit="in" start="0.254"/>
    <Float64 name="g" valueReference="8" description="Gravity (default: the thesis's w_r/m_r = 49 lbf / 1.52 slug)" causality="parameter" variability="fixed" initial="exact" unit="m/s2" start="9.825789473684212"/>
    <Float64 name="k_r" valueReference="9" description="Rear wheel rate, per wheel" causality="parameter" variability="tunable" initial="exact" unit="N/m" displayUnit="lbf/ft" start="4348.983075287496"/>
    <Float64 name="k_f" valueReference="10" description="Front wheel rate, per wheel" causality="parameter" variability="tunable" initial="exact" unit="N/m" displayUnit="lbf/ft" start="4348.983075287496"/>
    <Float64 name="c_r" valueReference="11" description="Rear wheel damping, per wheel" causality="parameter" variability="tunable" initial="exact" unit="N.s/m" displayUnit="lbf.s/ft" start="29.187805874412724"/>
    <Float64 name="c_f" valueReference="12" description="Front wheel damping, per wheel" causality="parameter" variability="tunable" initial="exact" unit="N.s/m" displayUnit="lbf.s/ft" start="29.187805874412724"/>
    <Float64 name="k_2" valueReference="13" description="Front mount spring (front_mount = compliant only)" causality="parameter" variability="tunable" initial="exact" unit="N/m" displayUnit="lbf/ft" start="40000"/>
    <Float64 name="c_2" valueReference="14" description="Front mount damper (front_mount = compliant only)" causality="parameter" variability="tunable" initial="exact" unit="N.s/m" displayUnit="lbf.s/ft" start="200"/>
    <Enumeration name="front_mount" valueReference="15" description="Front axle joint" causality="parameter" variability="fixed" initial="exact" declaredType="FrontMount" start="1"/>
    <Enumeration name="coupling" valueReference="16" description="Roll-pitch coupling of the equations of motion" causality="parameter" variability="fixed" initial="exact" declaredType="Coupling" start="2"/>
    <Enumeration name="solver" valueReference="17" description="Integration scheme" causality="parameter" variability="fixed" initial="exact" declaredType="Solver" start="1"/>
    <Float64 name="solver_step" valueReference="18" description="Internal step of the euler solver (DYNAMO's DT)" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.001"/>
    <Float64 name="y_0" valueReference="19" description="Initial vertical displacement of the c.g." causality="parameter" variability="fixed" initial="exact" unit="m" displayUnit="ft" start="0"/>
    <Float64 name="theta_x_0" valueReference="20" description="Initial roll angle" causality="parameter" variability="fixed" initial="exact" unit="rad" start="0"/>
    <Float64 name="theta_z_0" valueReference="21" description="Initial pitch angle" causality="parameter" variability="fixed" initial="exact" unit="rad" start="0"/>
    <Float64 name="y_dot_0" valueReference="22" description="Initial vertical velocity" causality="parameter" variability="fixed" initial="exact" unit="m/s" start="0"/>
    <Float64 name="theta_x_dot_0" valueReference="23" description="Initial roll rate" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="0"/>
    <Float64 name="theta_z_dot_0" valueReference="24" description="Initial pitch rate" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="0"/>
    <Float64 name="z_rl" valueReference="25" description="Ground displacement under the rear-left wheel, positive up" causality="input" variability="continuous" initial="exact" unit="m" start="0"/>
    <Float64 name="z_rr" valueReference="26" description="Ground displacement under the rear-right wheel, positive up" causality="input" variability="continuous" initial="exact" unit="m" start="0"/>
    <Float64 name="z_fl" valueReference="27" description="Ground displacement under the front-left wheel, positive up" causality="input" variability="continuous" initial="exact" unit="m" start="0"/>
    <Float64 name="z_fr" valueReference="28" description="Ground displacement under the front-right wheel, positive up" causality="input" variability="continuous" initial="exact" unit="m" start="0"/>
    <Float64 name="F_y" valueReference="29" description="External vertical force on the sprung mass, positive up" causality="input" variability="continuous" initial="exact" unit="N" start="0"/>
    <Float64 name="M_x" valueReference="30" description="External roll moment (positive: right side down)" causality="input" variability="continuous" initial="exact" unit="N.m" start="0"/>
    <Float64 name="M_z" valueReference="31" description="External pitch moment (positive: nose up)" causality="input" variability="continuous" initial="exact" unit="N.m" start="0"/>
    <Float64 name="y" valueReference="32" description="Vertical displacement of the c.g. from static equilibrium, positive up" causality="output" variability="continuous" initial="calculated" unit="m" reinit="true"/>
    <Float64 name="y_dot" valueReference="33" description="Vertical velocity of the c.g." causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="y_ddot" valueReference="34" description="Vertical acceleration of the c.g." causality="output" variability="continuous" initial="calculated" unit="m/s2"/>
    <Float64 name="theta_x" valueReference="35" description="Roll angle, positive right side down" causality="output" variability="continuous" initial="calculated" unit="rad" reinit="true"/>
    <Float64 name="theta_x_dot" valueReference="36" description="Roll rate" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="theta_x_ddot" valueReference="37" description="Roll acceleration" causality="output" variability="continuous" initial="calculated" unit="rad/s2"/>
    <Float64 name="theta_z" valueReference="38" description="Pitch angle, positive nose up" causality="output" variability="continuous" initial="calculated" unit="rad" reinit="true"/>
    <Float64 name="theta_z_dot" valueReference="39" description="Pitch rate" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="theta_z_ddot" valueReference="40" description="Pitch acceleration" causality="output" variability="continuous" initial="calculated" unit="rad/s2"/>
    <Float64 name="y_a" valueReference="41" description="Front axle pin displacement (y + b theta_z when pinned)" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="F_rl" valueReference="42" description="Dynamic force of the rear-left wheel on the body, positive up" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="F_rr" valueReference="43" description="Dynamic force of the rear-right wheel on the body, positive up" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="F_fl" valueReference="44" description="Dynamic force of the front-left wheel on the body, positive up" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="F_fr" valueReference="45" description="Dynamic force of the front-right wheel on the body, positive up" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="N_rl" valueReference="46" description="Total load of the rear-left wheel: static share plus dynamic force" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="N_rr" valueReference="47" description="Total load of the rear-right wheel: static share plus dynamic force" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="N_fl" valueReference="48" description="Total load of the front-left wheel: static share plus dynamic force" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="N_fr" valueReference="49" description="Total load of the front-right wheel: static share plus dynamic force" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Boolean name="lift_off" valueReference="50" description="Bilateral: true while any wheel load is below zero (the linear model goes on as if the wheel pulled); unilateral: true while any support is off the ground" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="f_1" valueReference="51" description="Undamped natural frequency of the lowest vibration mode" causality="calculatedParameter" variability="tunable" initial="calculated" unit="Hz"/>
    <Float64 name="f_2" valueReference="52" description="Undamped natural frequency of the second vibration mode" causality="calculatedParameter" variability="tunable" initial="calculated" unit="Hz"/>
    <Float64 name="f_3" valueReference="53" description="Undamped natural frequency of the highest vibration mode" causality="calculatedParameter" variability="tunable" initial="calculated" unit="Hz"/>
    <Float64 name="zeta_1" valueReference="54" description="Damping ratio of the mode of f_1" causality="calculatedParameter" variability="tunable" initial="calculated" unit="1"/>
    <Float64 name="zeta_2" valueReference="55" description="Damping ratio of the mode of f_2" causality="calculatedParameter" variability="tunable" initial="calculated" unit="1"/>
    <Float64 name="zeta_3" valueReference="56" description="Damping ratio of the mode of f_3" causality="calculatedParameter" variability="tunable" initial="calculated" unit="1"/>
    <Enumeration name="contact" valueReference="57" description="Wheel-ground contact law" causality="parameter" variability="fixed" initial="exact" declaredType="Contact" start="2"/>
    <Boolean name="contact_rl" valueReference="58" description="True while the rear-left wheel is on the ground (always true when bilateral)" causality="output" variability="discrete" initial="calculated"/>
    <Boolean name="contact_rr" valueReference="59" description="True while the rear-right wheel is on the ground (always true when bilateral)" causality="output" variability="discrete" initial="calculated"/>
    <Boolean name="contact_f" valueReference="60" description="True while the front pair is on the ground (always true when bilateral)" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="zdot_rl" valueReference="61" description="Ground rate under the rear-left wheel: the slope of z_rl over the coming step (as fmi2SetRealInputDerivatives of z_rl), so the ground is linear over the step instead of held; at an instant it enters the accelerations, wheel forces and contact switching, not the positions and velocities" causality="input" variability="continuous" initial="exact" unit="m/s" start="0"/>
    <Float64 name="zdot_rr" valueReference="62" description="Ground rate under the rear-right wheel: the slope of z_rr over the coming step (as fmi2SetRealInputDerivatives of z_rr), so the ground is linear over the step instead of held; at an instant it enters the accelerations, wheel forces and contact switching, not the positions and velocities" causality="input" variability="continuous" initial="exact" unit="m/s" start="0"/>
    <Float64 name="zdot_fl" valueReference="63" description="Ground rate under the front-left wheel: the slope of z_fl over the coming step (as fmi2SetRealInputDerivatives of z_fl), so the ground is linear over the step instead of held; at an instant it enters the accelerations, wheel forces and contact switching, not the positions and velocities" causality="input" variability="continuous" initial="exact" unit="m/s" start="0"/>
    <Float64 name="zdot_fr" valueReference="64" description="Ground rate under the front-right wheel: the slope of z_fr over the coming step (as fmi2SetRealInputDerivatives of z_fr), so the ground is linear over the step instead of held; at an instant it enters the accelerations, wheel forces and contact switching, not the positions and velocities" causality="input" variability="continuous" initial="exact" unit="m/s" start="0"/>
    <Float64 name="s_y_dot" valueReference="65" description="Model-exchange state: y_dot less the dampers' response to the ground displacement (M^-1 C_w u of the supports on the ground); an ideal ground step leaves it unchanged, so the dampers' impulse appears in y_dot" causality="local" variability="continuous" initial="calculated" unit="m/s" reinit="true"/>
    <Float64 name="s_theta_x_dot" valueReference="66" description="Model-exchange state: theta_x_dot less the dampers' response to the ground displacement" causality="local" variability="continuous" initial="calculated" unit="rad/s" reinit="true"/>
    <Float64 name="s_theta_z_dot" valueReference="67" description="Model-exchange state: theta_z_dot less the dampers' response to the ground displacement" causality="local" variability="continuous" initial="calculated" unit="rad/s" reinit="true"/>
    <Float64 name="s_y_a" valueReference="68" description="Model-exchange state: the compliant mount's axle pin y_a less its damper's response to the front ground displacement (inert, zero, when pinned)" causality="local" variability="continuous" initial="calculated" unit="m" reinit="true"/>
    <Float64 name="der(y)" valueReference="69" description="Rate of the state y (equals y_dot)" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="32"/>
    <Float64 name="der(theta_x)" valueReference="70" description="Rate of the state theta_x (equals theta_x_dot)" causality="local" variability="continuous" initial="calculated" unit="rad/s" derivative="35"/>
    <Float64 name="der(theta_z)" valueReference="71" description="Rate of the state theta_z (equals theta_z_dot)" causality="local" variability="continuous" initial="calculated" unit="rad/s" derivative="38"/>
    <Float64 name="der(s_y_dot)" valueReference="72" description="Rate of the state s_y_dot" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="65"/>
    <Float64 name="der(s_theta_x_dot)" valueReference="73" description="Rate of the state s_theta_x_dot" causality="local" variability="continuous" initial="calculated" unit="rad/s2" derivative="66"/>
    <Float64 name="der(s_theta_z_dot)" valueReference="74" description="Rate of the state s_theta_z_dot" causality="local" variability="continuous" initial="calculated" unit="rad/s2" derivative="67"/>
    <Float64 name="der(s_y_a)" valueReference="75" description="Rate of the state s_y_a" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="68"/>
    <Float64 name="switch_spring_rl" valueReference="76" description="Event indicator (unilateral contact): the rear-left wheel's spring load, its static share less its spring rate times its compression from static; the wheel is on the ground while this and switch_load_rl are both positive (constant 1 when bilateral)" causality="local" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="switch_load_rl" valueReference="77" description="Event indicator (unilateral contact): the rear-left wheel's total load, spring and damper; the wheel is on the ground while this and switch_spring_rl are both positive (constant 1 when bilateral)" causality="local" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="switch_spring_rr" valueReference="78" description="Event indicator (unilateral contact): the rear-right wheel's spring load, its static share less its spring rate times its compression from static; the wheel is on the ground while this and switch_load_rr are both positive (constant 1 when bilateral)" causality="local" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="switch_load_rr" valueReference="79" description="Event indicator (unilateral contact): the rear-right wheel's total load, spring and damper; the wheel is on the ground while this and switch_spring_rr are both positive (constant 1 when bilateral)" causality="local" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="switch_spring_f" valueReference="80" description="Event indicator (unilateral contact): the front pair's spring load (both front wheels, through the axle pin), its static share less its spring rate times its compression from static; the pair is on the ground while this and switch_load_f are both positive (constant 1 when bilateral)" causality="local" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="switch_load_f" valueReference="81" description="Event indicator (unilateral contact): the front pair's total load, spring and damper; the pair is on the ground while this and switch_spring_f are both positive (constant 1 when bilateral)" causality="local" variability="continuous" initial="calculated" unit="N"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="32" dependencies="" dependenciesKind=""/>
    <Output valueReference="33" dependencies="25 26 27 28 65" dependenciesKind="tunable tunable tunable tunable constant"/>
    <Output valueReference="34" dependencies="25 26 27 28 29 32 35 38 61 62 63 64 65 66 67 68" dependenciesKind="tunable tunable tunable tunable fixed tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
    <Output valueReference="35" dependencies="" dependenciesKind=""/>
    <Output valueReference="36" dependencies="25 26 66" dependenciesKind="tunable tunable constant"/>
    <Output valueReference="37" dependencies="25 26 27 28 30 32 35 38 61 62 65 66 67" dependenciesKind="tunable tunable tunable tunable fixed tunable tunable tunable tunable tunable tunable tunable tunable"/>
    <Output valueReference="38" dependencies="" dependenciesKind=""/>
    <Output valueReference="39" dependencies="25 26 27 28 67" dependenciesKind="tunable tunable tunable tunable constant"/>
    <Output valueReference="40" dependencies="25 26 27 28 31 32 35 38 61 62 63 64 65 66 67 68" dependenciesKind="tunable tunable tunable tunable fixed tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
    <Output valueReference="41" dependencies="27 28 32 38 68" dependenciesKind="tunable tunable constant fixed constant"/>
    <Output valueReference="42" dependencies="25 26 27 28 32 35 38 61 65 66 67" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
    <Output valueReference="43" dependencies="25 26 27 28 32 35 38 62 65 66 67" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
    <Output valueReference="44" dependencies="25 26 27 28 32 38 63 64 65 67 68" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
    <Output valueReference="45" dependencies="25 26 27 28 32 38 63 64 65 67 68" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
    <Output valueReference="46" dependencies="25 26 27 28 32 35 38 61 65 66 67" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
    <Output valueReference="47" dependencies="25 26 27 28 32 35 38 62 65 66 67" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
    <Output valueReference="48" dependencies="25 26 27 28 32 38 63 64 65 67 68" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
    <Output valueReference="49" dependencies="25 26 27 28 32 38 63 64 65 67 68" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
    <Output valueReference="50" dependencies="25 26 27 28 32 35 38 61 62 63 64 65 66 67 68" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="58" dependencies="25 26 27 28 32 35 38 61 65 66 67" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="59" dependencies="25 26 27 28 32 35 38 62 65 66 67" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="60" dependencies="25 26 27 28 32 38 63 64 65 67 68" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="69" dependencies="25 26 27 28 65" dependenciesKind="tunable tunable tunable tunable constant"/>
    <ContinuousStateDerivative valueReference="70" dependencies="25 26 66" dependenciesKind="tunable tunable constant"/>
    <ContinuousStateDerivative valueReference="71" dependencies="25 26 27 28 67" dependenciesKind="tunable tunable tunable tunable constant"/>
    <ContinuousStateDerivative valueReference="72" dependencies="25 26 27 28 29 32 35 38 65 66 67 68" dependenciesKind="tunable tunable tunable tunable fixed tunable tunable tunable tunable tunable tunable tunable"/>
    <ContinuousStateDerivative valueReference="73" dependencies="25 26 27 28 30 32 35 38 65 66 67" dependenciesKind="tunable tunable tunable tunable fixed tunable tunable tunable tunable tunable tunable"/>
    <ContinuousStateDerivative valueReference="74" dependencies="25 26 27 28 31 32 35 38 65 66 67 68" dependenciesKind="tunable tunable tunable tunable fixed tunable tunable tunable tunable tunable tunable tunable"/>
    <ContinuousStateDerivative valueReference="75" dependencies="25 26 27 28 32 38 65 67 68" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
    <InitialUnknown valueReference="32" dependencies="19" dependenciesKind="constant"/>
    <InitialUnknown valueReference="33" dependencies="22" dependenciesKind="constant"/>
    <InitialUnknown valueReference="34" dependencies="0 3 4 5 6 9 10 11 12 13 14 15 19 20 21 22 23 24 25 26 27 28 29 61 62 63 64" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="35" dependencies="20" dependenciesKind="constant"/>
    <InitialUnknown valueReference="36" dependencies="23" dependenciesKind="constant"/>
    <InitialUnknown valueReference="37" dependencies="0 1 3 5 6 7 8 9 11 16 19 20 21 22 23 24 25 26 30 61 62" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="38" dependencies="21" dependenciesKind="constant"/>
    <InitialUnknown valueReference="39" dependencies="24" dependenciesKind="constant"/>
    <InitialUnknown valueReference="40" dependencies="0 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 19 20 21 22 23 24 25 26 27 28 31 61 62 63 64" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="41" dependencies="4 10 13 15 19 21 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="42" dependencies="3 6 9 11 19 20 21 22 23 24 25 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="43" dependencies="3 5 9 11 19 20 21 22 23 24 26 62" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="44" dependencies="4 10 12 13 14 15 19 21 22 24 27 28 63 64" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="45" dependencies="4 10 12 13 14 15 19 21 22 24 27 28 63 64" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="46" dependencies="0 3 4 5 6 8 9 11 19 20 21 22 23 24 25 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="47" dependencies="0 3 4 5 6 8 9 11 19 20 21 22 23 24 26 62" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="48" dependencies="0 3 4 8 10 12 13 14 15 19 21 22 24 27 28 63 64" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="49" dependencies="0 3 4 8 10 12 13 14 15 19 21 22 24 27 28 63 64" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="50" dependencies="0 3 4 5 6 8 9 10 11 12 13 14 15 19 20 21 22 23 24 25 26 27 28 61 62 63 64" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="51" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="52" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="53" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="54" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="55" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="56" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="58" dependencies="0 3 4 5 6 8 9 11 19 20 21 22 23 24 25 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="59" dependencies="0 3 4 5 6 8 9 11 19 20 21 22 23 24 26 62" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="60" dependencies="0 3 4 8 10 12 13 14 15 19 21 22 24 27 28 63 64" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="65" dependencies="0 11 12 14 15 19 20 21 22 25 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="66" dependencies="1 5 6 11 19 20 23 25 26" dependenciesKind="dependent dependent dependent dependent dependent dependent constant dependent dependent"/>
    <InitialUnknown valueReference="67" dependencies="2 3 4 11 12 14 15 19 20 21 24 25 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="68" dependencies="4 10 12 13 14 15 19 21 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="69" dependencies="22" dependenciesKind="constant"/>
    <InitialUnknown valueReference="70" dependencies="23" dependenciesKind="constant"/>
    <InitialUnknown valueReference="71" dependencies="24" dependenciesKind="constant"/>
    <InitialUnknown valueReference="72" dependencies="0 3 4 5 6 9 10 11 12 13 14 15 19 20 21 22 23 24 25 26 27 28 29" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="73" dependencies="0 1 3 5 6 7 8 9 11 16 19 20 21 22 23 24 25 26 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="74" dependencies="0 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 19 20 21 22 23 24 25 26 27 28 31" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="75" dependencies="4 12 14 15 19 21 22 24" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <EventIndicator valueReference="76" dependencies="25 32 35 38" dependenciesKind="tunable tunable tunable tunable"/>
    <EventIndicator valueReference="77" dependencies="25 26 27 28 32 35 38 61 65 66 67" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
    <EventIndicator valueReference="78" dependencies="26 32 35 38" dependenciesKind="tunable tunable tunable tunable"/>
    <EventIndicator valueReference="79" dependencies="25 26 27 28 32 35 38 62 65 66 67" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
    <EventIndicator valueReference="80" dependencies="27 28 32 38 68" dependenciesKind="tunable tunable tunable tunable tunable"/>
    <EventIndicator valueReference="81" dependencies="25 26 27 28 32 38 63 64 65 67 68" dependenciesKind="tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable tunable"/>
  </ModelStructure>
</fmiModelDescription>
