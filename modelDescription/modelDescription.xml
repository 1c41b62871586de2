<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="RingTire" guid="{6aa25b2d-4fcd-1db4-9968-f4183fe0776b}" description="Nonlinear circular ring tire model with rotating effects (Vu, Duhamel, Abbadi, Yin, Gaudin): rolling-tire vibrations 0-400 Hz about the loaded, rotating stationary state" author="RingTire developers" version="0.1.0" license="MIT OR Apache-2.0" generationTool="RingTire 0.1.0 (fmi2-cs)" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="RingTire" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="1" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="N/m2">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="AngularVelocity">
      <Real quantity="AngularVelocity" unit="rad/s"/>
    </SimpleType>
    <SimpleType name="Damping">
      <Real quantity="TranslationalDampingConstant" unit="N.s/m"/>
    </SimpleType>
    <SimpleType name="Density">
      <Real quantity="Density" unit="kg/m3"/>
    </SimpleType>
    <SimpleType name="Energy">
      <Real quantity="Energy" unit="J"/>
    </SimpleType>
    <SimpleType name="Force">
      <Real quantity="Force" unit="N"/>
    </SimpleType>
    <SimpleType name="InverseTime">
      <Real quantity="InverseTime" unit="1/s"/>
    </SimpleType>
    <SimpleType name="Length">
      <Real quantity="Length" unit="m"/>
    </SimpleType>
    <SimpleType name="Pressure">
      <Real quantity="Pressure" unit="Pa"/>
    </SimpleType>
    <SimpleType name="Ratio">
      <Real quantity="Ratio" unit="1"/>
    </SimpleType>
    <SimpleType name="SidewallStiffness">
      <Real quantity="StiffnessPerLength" unit="N/m2"/>
    </SimpleType>
    <SimpleType name="Stiffness">
      <Real quantity="TranslationalStiffness" unit="N/m"/>
    </SimpleType>
    <SimpleType name="Time">
      <Real quantity="Time" unit="s"/>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logInit" description="Stationary solve and linearisation at initialisation"/>
    <Category name="logStep" description="Time-step sizes and factorisations"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning (reported when enabled)"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard (always reported)"/>
    <Category name="logStatusError" description="Messages with status fmi2Error (always reported)"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal (always reported)"/>
    <Category name="logAll" description="Enables or disables all categories at once"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="0.1" stepSize="0.0001"/>
  <ModelVariables>
    <!-- index="1" -->
    <ScalarVariable name="E" valueReference="0" description="Young modulus of the tread ring" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Pressure" min="100000.0" max="1000000000000.0" start="2661100000.0"/>
    </ScalarVariable>
    <!-- index="2" -->
    <ScalarVariable name="rho" valueReference="1" description="Density of the tread ring" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Density" min="1.0" max="100000.0" start="1160.7"/>
    </ScalarVariable>
    <!-- index="3" -->
    <ScalarVariable name="R" valueReference="2" description="Radius of the ring&apos;s neutral fibre" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" min="0.01" max="10.0" start="0.285"/>
    </ScalarVariable>
    <!-- index="4" -->
    <ScalarVariable name="thickness" valueReference="3" description="Thickness e of the tread beam; must be &gt; 0 and &lt;= R/2" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" min="0.0" max="5.0" start="0.01"/>
    </ScalarVariable>
    <!-- index="5" -->
    <ScalarVariable name="width" valueReference="4" description="Width b of the tread beam; must be &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" min="0.0" max="10.0" start="0.085"/>
    </ScalarVariable>
    <!-- index="6" -->
    <ScalarVariable name="nu" valueReference="5" description="Poisson coefficient (shear modulus G = E / (2 (1 + nu)))" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Ratio" min="-0.99" max="0.5" start="0.3"/>
    </ScalarVariable>
    <!-- index="7" -->
    <ScalarVariable name="kR" valueReference="6" description="Radial sidewall stiffness per unit length of ring; must be &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="SidewallStiffness" min="0.0" max="1000000000000.0" start="4350000.0"/>
    </ScalarVariable>
    <!-- index="8" -->
    <ScalarVariable name="kTheta" valueReference="7" description="Tangential sidewall stiffness per unit length of ring; must be &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="SidewallStiffness" min="0.0" max="1000000000000.0" start="319000.0"/>
    </ScalarVariable>
    <!-- index="9" -->
    <ScalarVariable name="pressure" valueReference="8" description="Inflation pressure (follower load p * width)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Pressure" min="0.0" max="10000000.0" start="250000.0"/>
    </ScalarVariable>
    <!-- index="10" -->
    <ScalarVariable name="Omega" valueReference="9" description="Rotation speed; positive rolls forward (+x), road speed Omega * R" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="AngularVelocity" min="-10000.0" max="10000.0" start="100.0"/>
    </ScalarVariable>
    <!-- index="11" -->
    <ScalarVariable name="load" valueReference="10" description="Vehicle load: stationary vertical force at the base (the paper&apos;s 250 kg)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Force" min="0.0" max="100000000.0" start="2452.5"/>
    </ScalarVariable>
    <!-- index="12" -->
    <ScalarVariable name="alphaM" valueReference="11" description="Rayleigh damping, mass-proportional coefficient (0 with betaK = 0: the paper&apos;s undamped model)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="InverseTime" min="0.0" max="1000000.0" start="10.0"/>
    </ScalarVariable>
    <!-- index="13" -->
    <ScalarVariable name="betaK" valueReference="12" description="Rayleigh damping, stiffness-proportional coefficient (damps the sidewalls too)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Time" min="0.0" max="1.0" start="2e-5"/>
    </ScalarVariable>
    <!-- index="14" -->
    <ScalarVariable name="newmarkBeta" valueReference="13" description="Newmark beta (integrator = 1); unconditionally stable for 2 beta &gt;= gamma &gt;= 1/2" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Ratio" min="0.0" max="1.0" start="0.25"/>
    </ScalarVariable>
    <!-- index="15" -->
    <ScalarVariable name="newmarkGamma" valueReference="14" description="Newmark gamma (integrator = 1)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Ratio" min="0.5" max="2.0" start="0.5"/>
    </ScalarVariable>
    <!-- index="16" -->
    <ScalarVariable name="maxStep" valueReference="15" description="Largest internal time step; a communication step is split into equal sub-steps" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Time" min="1e-9" max="1.0" start="0.0001"/>
    </ScalarVariable>
    <!-- index="17" -->
    <ScalarVariable name="rhoInf" valueReference="16" description="High-frequency spectral radius of generalised-alpha (integrator = 2)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Ratio" min="0.0" max="1.0" start="0.9"/>
    </ScalarVariable>
    <!-- index="18" -->
    <ScalarVariable name="contact" valueReference="54" description="Base condition: 1 prescribed base force (baseFx, baseFz; the paper&apos;s), 2 road (contact spring and damper on roadZ; cannot pull)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <!-- index="19" -->
    <ScalarVariable name="kContact" valueReference="17" description="Road contact stiffness between the base node and the road (contact = 2); must be &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Stiffness" min="0.0" max="1000000000000.0" start="2000000.0"/>
    </ScalarVariable>
    <!-- index="20" -->
    <ScalarVariable name="cContact" valueReference="18" description="Road contact damping (contact = 2)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Damping" min="0.0" max="1000000000.0" start="50.0"/>
    </ScalarVariable>
    <!-- index="21" -->
    <ScalarVariable name="nodes" valueReference="50" description="Number of nodes on the circumference" causality="parameter" variability="fixed" initial="exact">
      <Integer min="8" max="65536" start="128"/>
    </ScalarVariable>
    <!-- index="22" -->
    <ScalarVariable name="scheme" valueReference="51" description="Discretisation: 1 staggered (converges, balances exactly), 2 collocated (the paper&apos;s, locks)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <!-- index="23" -->
    <ScalarVariable name="integrator" valueReference="52" description="Time integrator: 1 Newmark (newmarkBeta, newmarkGamma), 2 generalised-alpha (rhoInf)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <!-- index="24" -->
    <ScalarVariable name="inputExtrapolation" valueReference="55" description="How an input set without derivatives is continued over a step from its value at the step&apos;s start (the value set before fmi2DoStep(t, h) is the input at t): 1 held (no overshoot; sample-and-hold delay h/2, phase lag omega h/2), 2 linear through the last two values, 3 quadratic through the last three (phase-accurate; a step in the input overshoots by 200 % over the next step). Each extrapolates over at most the shortest of the last intervals. Derivatives set with fmi2SetRealInputDerivatives take precedence" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="3" start="3"/>
    </ScalarVariable>
    <!-- index="25" -->
    <ScalarVariable name="nonlinear" valueReference="60" description="Geometrically nonlinear stationary state (false: linear about the undeformed ring)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index="26" -->
    <ScalarVariable name="baseFx" valueReference="20" description="Dynamic contact force at the base, x (forward)" causality="input" variability="continuous">
      <Real declaredType="Force" start="0.0"/>
    </ScalarVariable>
    <!-- index="27" -->
    <ScalarVariable name="baseFz" valueReference="21" description="Dynamic contact force at the base, z (up)" causality="input" variability="continuous">
      <Real declaredType="Force" start="0.0"/>
    </ScalarVariable>
    <!-- index="28" -->
    <ScalarVariable name="hubX" valueReference="22" description="Wheel-centre displacement from its stationary position, x (forward)" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.0"/>
    </ScalarVariable>
    <!-- index="29" -->
    <ScalarVariable name="hubZ" valueReference="23" description="Wheel-centre displacement from its stationary position, z (up)" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.0"/>
    </ScalarVariable>
    <!-- index="30" -->
    <ScalarVariable name="roadZ" valueReference="24" description="Road height under the contact point relative to its stationary level (contact = 2)" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.0"/>
    </ScalarVariable>
    <!-- index="31" -->
    <ScalarVariable name="hubFx" valueReference="30" description="Total force of the ring on the wheel centre, x (forward)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <!-- index="32" -->
    <ScalarVariable name="hubFz" valueReference="31" description="Total force of the ring on the wheel centre, z (up); equals load at rest" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <!-- index="33" -->
    <ScalarVariable name="baseU" valueReference="32" description="Total radial displacement of the base node (positive outwards, i.e. down)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <!-- index="34" -->
    <ScalarVariable name="baseW" valueReference="33" description="Total tangential displacement of the base node (positive along the material flow, i.e. backwards)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <!-- index="35" -->
    <ScalarVariable name="energy" valueReference="34" description="Mechanical energy of the vibration about the stationary state" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy"/>
    </ScalarVariable>
    <!-- index="36" -->
    <ScalarVariable name="contactForce" valueReference="35" description="Vertical contact force on the base: road contact force (&gt;= 0, zero while airborne) for contact = 2, load + baseFz for contact = 1" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <!-- index="37" -->
    <ScalarVariable name="staticBaseU" valueReference="40" description="Stationary radial displacement of the base node" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <!-- index="38" -->
    <ScalarVariable name="staticBaseW" valueReference="41" description="Stationary tangential displacement of the base node" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <!-- index="39" -->
    <ScalarVariable name="staticHubFz" valueReference="42" description="Stationary vertical wheel-centre force (equals load for the staggered scheme)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <!-- index="40" -->
    <ScalarVariable name="verticalStiffness" valueReference="43" description="Static vertical stiffness at the contact point of the loaded, rotating tyre" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Stiffness"/>
    </ScalarVariable>
    <!-- index="41" -->
    <ScalarVariable name="longitudinalStiffness" valueReference="44" description="Static longitudinal stiffness at the contact point of the loaded, rotating tyre" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Stiffness"/>
    </ScalarVariable>
    <!-- index="42" -->
    <ScalarVariable name="newtonResidual" valueReference="45" description="Final residual of the stationary solve, relative to the applied force scale" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Ratio"/>
    </ScalarVariable>
    <!-- index="43" -->
    <ScalarVariable name="newtonIterations" valueReference="53" description="Newton iterations of the stationary solve" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Integer/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="31" dependencies="28 29"/>
      <Unknown index="32" dependencies="28 29"/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies="28 29"/>
      <Unknown index="36" dependencies="27 30"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="31" dependencies="1 2 3 4 5 6 7 8 9 10 11 21 22 25 28 29"/>
      <Unknown index="32" dependencies="1 2 3 4 5 6 7 8 9 10 11 21 22 25 28 29"/>
      <Unknown index="33" dependencies="1 2 3 4 5 6 7 8 9 10 11 21 22 25"/>
      <Unknown index="34" dependencies="1 2 3 4 5 6 7 8 9 10 11 21 22 25"/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies="11 18 19 27 30"/>
      <Unknown index="37" dependencies="1 2 3 4 5 6 7 8 9 10 11 21 22 25"/>
      <Unknown index="38" dependencies="1 2 3 4 5 6 7 8 9 10 11 21 22 25"/>
      <Unknown index="39" dependencies="1 2 3 4 5 6 7 8 9 10 11 21 22 25"/>
      <Unknown index="40" dependencies="1 2 3 4 5 6 7 8 9 10 11 21 22 25"/>
      <Unknown index="41" dependencies="1 2 3 4 5 6 7 8 9 10 11 21 22 25"/>
      <Unknown index="42" dependencies="1 2 3 4 5 6 7 8 9 10 11 21 22 25"/>
      <Unknown index="43" dependencies="1 2 3 4 5 6 7 8 9 10 11 21 22 25"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
