<?xml version="1.0" encoding="utf-8"?>
<!-- The rover on the terrain, for libcosim (OSP system structure; `cosim run` or libcosimpy's
     CosimExecution.from_osp_config_file).  The sources are relative to this file: the FMUs where
     the project's build (fmu_build) writes them.  The terrain's ground displacements under the
     four wheels drive the rover's inputs, and its exact ground rates zdot_* the rover's zdot_*
     (the slope of the ground over each step: a first-order hold, which libcosim gets no other
     way); a 2 cm half-sine bump at 1.2 m/s under Mars gravity.  The rover is the physical model,
     set explicitly: full coupling (coupling = 2) and wheels that push only (contact = 2,
     unilateral), so on Mars its wheels leave the ground over the bump (lift_off, loads zero)
     and land again.  The switches are Integers: libcosim ignores FMI 2.0 Enumerations. -->
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
    <StartTime>0.0</StartTime>
    <BaseStepSize>0.001</BaseStepSize>
    <Algorithm>fixedStep</Algorithm>
    <Simulators>
        <Simulator name="terrain" source="../target/fmu/Terrain.fmu">
            <InitialValues>
                <InitialValue variable="speed">
                    <Real value="1.2"/>
                </InitialValue>
                <InitialValue variable="height">
                    <Real value="0.02"/>
                </InitialValue>
            </InitialValues>
        </Simulator>
        <Simulator name="rover" source="../target/fmu/MarsRover.fmu">
            <InitialValues>
                <InitialValue variable="g">
                    <Real value="3.72076"/>
                </InitialValue>
                <InitialValue variable="coupling">
                    <Integer value="2"/>
                </InitialValue>
                <InitialValue variable="contact">
                    <Integer value="2"/>
                </InitialValue>
            </InitialValues>
        </Simulator>
    </Simulators>
    <Connections>
        <VariableConnection>
            <Variable simulator="terrain" name="z_rl"/>
            <Variable simulator="rover" name="z_rl"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="terrain" name="z_rr"/>
            <Variable simulator="rover" name="z_rr"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="terrain" name="z_fl"/>
            <Variable simulator="rover" name="z_fl"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="terrain" name="z_fr"/>
            <Variable simulator="rover" name="z_fr"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="terrain" name="zdot_rl"/>
            <Variable simulator="rover" name="zdot_rl"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="terrain" name="zdot_rr"/>
            <Variable simulator="rover" name="zdot_rr"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="terrain" name="zdot_fl"/>
            <Variable simulator="rover" name="zdot_fl"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="terrain" name="zdot_fr"/>
            <Variable simulator="rover" name="zdot_fr"/>
        </VariableConnection>
    </Connections>
</OspSystemStructure>
