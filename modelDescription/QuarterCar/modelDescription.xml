<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="QuarterCar" guid="{e4e8b791-42a1-50c9-a682-79c0630bfd9a}" description="Quarter car (sprung and unsprung mass, suspension spring and damper) driven by the tyre&apos;s wheel-centre force" author="RingTire developers" version="0.1.0" license="MIT OR Apache-2.0" generationTool="RingTire 0.1.0 (fmi2-cs)" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="QuarterCar" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="1" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Acceleration">
      <Real quantity="Acceleration" unit="m/s2"/>
    </SimpleType>
    <SimpleType name="Damping">
      <Real quantity="TranslationalDampingConstant" unit="N.s/m"/>
    </SimpleType>
    <SimpleType name="Force">
      <Real quantity="Force" unit="N"/>
    </SimpleType>
    <SimpleType name="Length">
      <Real quantity="Length" unit="m"/>
    </SimpleType>
    <SimpleType name="Mass">
      <Real quantity="Mass" unit="kg"/>
    </SimpleType>
    <SimpleType name="Stiffness">
      <Real quantity="TranslationalStiffness" unit="N/m"/>
    </SimpleType>
    <SimpleType name="Time">
      <Real quantity="Time" unit="s"/>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning (reported when enabled)"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard (always reported)"/>
    <Category name="logStatusError" description="Messages with status fmi2Error (always reported)"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal (always reported)"/>
    <Category name="logAll" description="Enables or disables all categories at once"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.0001"/>
  <ModelVariables>
    <!-- index="1" -->
    <ScalarVariable name="ms" valueReference="0" description="Sprung mass (body share of this corner)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Mass" min="0.001" max="1000000.0" start="210.0"/>
    </ScalarVariable>
    <!-- index="2" -->
    <ScalarVariable name="mu" valueReference="1" description="Unsprung mass (wheel and axle, without the tyre ring)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Mass" min="0.001" max="1000000.0" start="40.0"/>
    </ScalarVariable>
    <!-- index="3" -->
    <ScalarVariable name="ks" valueReference="2" description="Suspension stiffness" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Stiffness" min="0.0" max="1000000000.0" start="16000.0"/>
    </ScalarVariable>
    <!-- index="4" -->
    <ScalarVariable name="cs" valueReference="3" description="Suspension damping" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Damping" min="0.0" max="100000000.0" start="1000.0"/>
    </ScalarVariable>
    <!-- index="5" -->
    <ScalarVariable name="g" valueReference="4" description="Gravity" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Acceleration" min="0.0" max="100.0" start="9.81"/>
    </ScalarVariable>
    <!-- index="6" -->
    <ScalarVariable name="maxStep" valueReference="5" description="Largest internal time step; a communication step is split into equal sub-steps" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Time" min="1e-9" max="1.0" start="0.0001"/>
    </ScalarVariable>
    <!-- index="7" -->
    <ScalarVariable name="inputExtrapolation" valueReference="40" description="How an input set without derivatives is continued over a step from its value at the step&apos;s start (the value set before fmi2DoStep(t, h) is the input at t): 1 held (no overshoot; sample-and-hold delay h/2, phase lag omega h/2), 2 linear through the last two values, 3 quadratic through the last three (phase-accurate; a step in the input overshoots by 200 % over the next step). Each extrapolates over at most the shortest of the last intervals. Derivatives set with fmi2SetRealInputDerivatives take precedence" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="3" start="3"/>
    </ScalarVariable>
    <!-- index="8" -->
    <ScalarVariable name="hubFz" valueReference="10" description="Vertical force of the tyre on the wheel centre (up); (ms + mu) g at static equilibrium" causality="input" variability="continuous">
      <Real declaredType="Force" start="2452.5"/>
    </ScalarVariable>
    <!-- index="9" -->
    <ScalarVariable name="hubZ" valueReference="20" description="Wheel-centre displacement from static equilibrium (up); no direct dependence on hubFz" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <!-- index="10" -->
    <ScalarVariable name="bodyZ" valueReference="21" description="Body displacement from static equilibrium (up)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <!-- index="11" -->
    <ScalarVariable name="bodyAcc" valueReference="22" description="Body acceleration (up)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration"/>
    </ScalarVariable>
    <!-- index="12" -->
    <ScalarVariable name="suspensionTravel" valueReference="23" description="Suspension compression from static equilibrium, hubZ - bodyZ" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <!-- index="13" -->
    <ScalarVariable name="staticHubFz" valueReference="30" description="Wheel-centre force at static equilibrium, (ms + mu) g: the tyre&apos;s load" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Force"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies="1 2 5"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
