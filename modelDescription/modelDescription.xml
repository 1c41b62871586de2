<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="RingTire" guid="{6989c096-f6bc-be2e-f0a0-cfb4c14860db}" description="Nonlinear circular ring tire model with rotating effects (Vu, Duhamel, Abbadi, Yin, Gaudin): rolling-tire vibrations 0-400 Hz about the loaded, rotating stationary state" author="RingTire developers" version="0.1.0" license="MIT OR Apache-2.0" generationTool="RingTire 0.1.0 (fmi2-cs)" variableNamingConvention="structured" numberOfEventIndicators="0">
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
    <Unit name="N.s/m2">
      <BaseUnit kg="1" m="-1" s="-1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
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
    <SimpleType name="Torque">
      <Real quantity="Torque" unit="N.m"/>
    </SimpleType>
    <SimpleType name="FootprintStiffness">
      <Real quantity="StiffnessPerLength" unit="N/m2"/>
    </SimpleType>
    <SimpleType name="FootprintDamping">
      <Real quantity="DampingPerLength" unit="N.s/m2"/>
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
    <ScalarVariable name="contact" valueReference="54" description="Base condition: 1 prescribed base force (baseFx, baseFz; the paper&apos;s), 2 road under the base node (contact spring and damper on roadZ; cannot pull), 3 footprint on the road `road` (distributed tread layer kFootprint, cFootprint; cannot pull)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="3" start="1"/>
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
    <ScalarVariable name="kFootprint" valueReference="80" description="Footprint contact: normal stiffness of the tread layer (e/2 thick) per unit length of ring at first touch; must be &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="FootprintStiffness" min="0.0" max="1000000000000.0" start="50000000.0"/>
    </ScalarVariable>
    <!-- index="22" -->
    <ScalarVariable name="cFootprint" valueReference="81" description="Footprint contact: normal damping of the tread layer per unit length of ring (never pulls)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="FootprintDamping" min="0.0" max="1000000000.0" start="1000.0"/>
    </ScalarVariable>
    <!-- index="23" -->
    <ScalarVariable name="contactPoints" valueReference="56" description="Footprint contact: contact points per element (between two nodes)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="64" start="4"/>
    </ScalarVariable>
    <!-- index="24" -->
    <ScalarVariable name="rollingRadius" valueReference="82" description="Footprint contact: the road passes under the wheel centre at Omega rollingRadius (0: the free radius R)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" min="0.0" max="10.0" start="0.0"/>
    </ScalarVariable>
    <!-- index="25" -->
    <ScalarVariable name="road" valueReference="57" description="Road under the footprint (contact = 3): 1 flat, 2 cleat, 3 bump (1 - cos), 4 step, 5 sine, 6 ISO 8608 random, 7 the file roadFile, 8 fed by the master (roadZ at roadQueryX ahead of the wheel centre)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="8" start="1"/>
    </ScalarVariable>
    <!-- index="26" -->
    <ScalarVariable name="roadHeight" valueReference="83" description="Height of the cleat (&gt; 0), the bump and the step (negative: down); amplitude of the sine; road = 8: the highest road the master will feed (the contact zone covers it)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" min="-1.0" max="1.0" start="0.01"/>
    </ScalarVariable>
    <!-- index="27" -->
    <ScalarVariable name="roadFeatureLength" valueReference="84" description="Length of the cleat and of the bump along the road; wavelength of the sine; must be &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" min="0.0" max="1000.0" start="0.02"/>
    </ScalarVariable>
    <!-- index="28" -->
    <ScalarVariable name="roadStart" valueReference="85" description="Road coordinate where the feature begins (the cleat&apos;s front face, the bump&apos;s start, the step, the start of the sine and of the random road), ahead of the wheel centre&apos;s start" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" min="-1000000.0" max="1000000.0" start="1.0"/>
    </ScalarVariable>
    <!-- index="29" -->
    <ScalarVariable name="roadEdgeRadius" valueReference="86" description="Radius of the cleat&apos;s two rounded top corners (0: sharp), at most half its length and its height" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- index="30" -->
    <ScalarVariable name="roadFade" valueReference="87" description="Length over which the sine and the random road fade in (smoothstep) from roadStart" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" min="0.0" max="1000000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index="31" -->
    <ScalarVariable name="roadClass" valueReference="58" description="ISO 8608 class of the random road: 1 A (smoothest) ... 8 H" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="8" start="2"/>
    </ScalarVariable>
    <!-- index="32" -->
    <ScalarVariable name="roadSeed" valueReference="59" description="Seed of the random road&apos;s phases" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="2147483647" start="1"/>
    </ScalarVariable>
    <!-- index="33" -->
    <ScalarVariable name="roadLength" valueReference="88" description="Length of road sampled ahead of the start (behind it, 2 R + 1 m): past it the road goes on level at its last height; a road file is taken whole" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" min="0.0" max="1000000.0" start="100.0"/>
    </ScalarVariable>
    <!-- index="34" -->
    <ScalarVariable name="roadStep" valueReference="89" description="Sampling step of the curved roads (bump, sine, random; each rounded cleat corner has at least 32 chords)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" min="1e-6" max="1.0" start="0.002"/>
    </ScalarVariable>
    <!-- index="35" -->
    <ScalarVariable name="roadFile" valueReference="70" description="Road file of road = 7, absolute or relative to the FMU&apos;s resources folder: a two-column table (s, z in m; # comments) or OpenCRG (.crg: the height along the reference line averaged over the tyre width)" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <!-- index="36" -->
    <ScalarVariable name="nodes" valueReference="50" description="Number of nodes on the circumference" causality="parameter" variability="fixed" initial="exact">
      <Integer min="8" max="65536" start="128"/>
    </ScalarVariable>
    <!-- index="37" -->
    <ScalarVariable name="scheme" valueReference="51" description="Discretisation: 1 staggered (converges, balances exactly), 2 collocated (the paper&apos;s, locks)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <!-- index="38" -->
    <ScalarVariable name="integrator" valueReference="52" description="Time integrator: 1 Newmark (newmarkBeta, newmarkGamma), 2 generalised-alpha (rhoInf)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <!-- index="39" -->
    <ScalarVariable name="inputExtrapolation" valueReference="55" description="How an input set without derivatives is continued over a step from its value at the step&apos;s start (the value set before fmi2DoStep(t, h) is the input at t): 1 held (no overshoot; sample-and-hold delay h/2, phase lag omega h/2), 2 linear through the last two values, 3 quadratic through the last three (phase-accurate; a step in the input overshoots by 200 % over the next step). Each extrapolates over at most the shortest of the last intervals. Derivatives set with fmi2SetRealInputDerivatives take precedence" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="3" start="3"/>
    </ScalarVariable>
    <!-- index="40" -->
    <ScalarVariable name="nonlinear" valueReference="60" description="Geometrically nonlinear stationary state (false: linear about the undeformed ring)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index="41" -->
    <ScalarVariable name="baseFx" valueReference="20" description="Dynamic contact force at the base, x (forward)" causality="input" variability="continuous">
      <Real declaredType="Force" start="0.0"/>
    </ScalarVariable>
    <!-- index="42" -->
    <ScalarVariable name="baseFz" valueReference="21" description="Dynamic contact force at the base, z (up)" causality="input" variability="continuous">
      <Real declaredType="Force" start="0.0"/>
    </ScalarVariable>
    <!-- index="43" -->
    <ScalarVariable name="hubX" valueReference="22" description="Wheel-centre displacement from its stationary position, x (forward)" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.0"/>
    </ScalarVariable>
    <!-- index="44" -->
    <ScalarVariable name="hubZ" valueReference="23" description="Wheel-centre displacement from its stationary position, z (up)" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.0"/>
    </ScalarVariable>
    <!-- index="45" -->
    <ScalarVariable name="roadZ" valueReference="24" description="Road height relative to its stationary level: under the contact point (contact = 2), at roadQueryX ahead of the wheel centre (contact = 3, road = 8)" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.0"/>
    </ScalarVariable>
    <!-- index="46" -->
    <ScalarVariable name="hubFx" valueReference="30" description="Total force of the ring on the wheel centre, x (forward)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <!-- index="47" -->
    <ScalarVariable name="hubFz" valueReference="31" description="Total force of the ring on the wheel centre, z (up); equals load at rest" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <!-- index="48" -->
    <ScalarVariable name="baseU" valueReference="32" description="Total radial displacement of the base node (positive outwards, i.e. down)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <!-- index="49" -->
    <ScalarVariable name="baseW" valueReference="33" description="Total tangential displacement of the base node (positive along the material flow, i.e. backwards)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <!-- index="50" -->
    <ScalarVariable name="energy" valueReference="34" description="Mechanical energy of the vibration about the stationary state" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy"/>
    </ScalarVariable>
    <!-- index="51" -->
    <ScalarVariable name="contactForce" valueReference="35" description="Vertical contact force on the ring: road contact force (&gt;= 0, zero while airborne) for contact = 2 and 3, load + baseFz for contact = 1" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <!-- index="52" -->
    <ScalarVariable name="hubMy" valueReference="90" description="Moment of the ring on the wheel centre about the axle (y, left: positive in the sense of forward rolling), from the tangential sidewall springs and their dampers" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <!-- index="53" -->
    <ScalarVariable name="loadedRadius" valueReference="91" description="Height of the wheel centre above the road under it (contact = 3; contact = 1, 2: above the base node&apos;s ring fibre)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <!-- index="54" -->
    <ScalarVariable name="deflection" valueReference="92" description="Free radius minus loaded radius (contact = 3: the free radius of the tread&apos;s outer surface, R + e/2; contact = 1, 2: R)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <!-- index="55" -->
    <ScalarVariable name="contactLength" valueReference="93" description="Length of the contact patches along x (contact = 3; 0 for the point contacts)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <!-- index="56" -->
    <ScalarVariable name="distance" valueReference="94" description="Road travelled since the start, Omega rollingRadius t (contact = 3), Omega R t otherwise" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <!-- index="57" -->
    <ScalarVariable name="staticBaseU" valueReference="40" description="Stationary radial displacement of the base node" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <!-- index="58" -->
    <ScalarVariable name="staticBaseW" valueReference="41" description="Stationary tangential displacement of the base node" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <!-- index="59" -->
    <ScalarVariable name="staticHubFz" valueReference="42" description="Stationary vertical wheel-centre force (equals load for the staggered scheme)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <!-- index="60" -->
    <ScalarVariable name="verticalStiffness" valueReference="43" description="Static vertical stiffness of the loaded, rotating tyre: at the contact point (contact = 1, 2), of the footprint on the road, dF/d(deflection) over +-2 % (contact = 3)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Stiffness"/>
    </ScalarVariable>
    <!-- index="61" -->
    <ScalarVariable name="longitudinalStiffness" valueReference="44" description="Static longitudinal stiffness at the contact point of the loaded, rotating tyre" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Stiffness"/>
    </ScalarVariable>
    <!-- index="62" -->
    <ScalarVariable name="roadQueryX" valueReference="95" description="road = 8: how far ahead of the wheel centre (x, forward) the road height roadZ is wanted at every communication point (0 otherwise); communication steps up to 0.01 s keep the footprint on road already fed" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <!-- index="63" -->
    <ScalarVariable name="newtonResidual" valueReference="45" description="Final residual of the stationary solve, relative to the applied force scale" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Ratio"/>
    </ScalarVariable>
    <!-- index="64" -->
    <ScalarVariable name="newtonIterations" valueReference="53" description="Newton iterations of the stationary solve" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Integer/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="46" dependencies="43 44"/>
      <Unknown index="47" dependencies="43 44"/>
      <Unknown index="48" dependencies=""/>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50" dependencies="43 44"/>
      <Unknown index="51" dependencies="42 45"/>
      <Unknown index="52" dependencies=""/>
      <Unknown index="53" dependencies="43 44"/>
      <Unknown index="54" dependencies="43 44"/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="46" dependencies="1 2 3 4 5 6 7 8 9 10 11 18 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 40 43 44"/>
      <Unknown index="47" dependencies="1 2 3 4 5 6 7 8 9 10 11 18 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 40 43 44"/>
      <Unknown index="48" dependencies="1 2 3 4 5 6 7 8 9 10 11 18 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 40"/>
      <Unknown index="49" dependencies="1 2 3 4 5 6 7 8 9 10 11 18 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 40"/>
      <Unknown index="50" dependencies=""/>
      <Unknown index="51" dependencies="11 18 19 42 45"/>
      <Unknown index="52" dependencies="1 2 3 4 5 6 7 8 9 10 11 18 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 40"/>
      <Unknown index="53" dependencies="1 2 3 4 5 6 7 8 9 10 11 18 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 40 43 44"/>
      <Unknown index="54" dependencies="1 2 3 4 5 6 7 8 9 10 11 18 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 40 43 44"/>
      <Unknown index="55" dependencies="1 2 3 4 5 6 7 8 9 10 11 18 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 40"/>
      <Unknown index="56" dependencies="1 2 3 4 5 6 7 8 9 10 11 18 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 40"/>
      <Unknown index="57" dependencies="1 2 3 4 5 6 7 8 9 10 11 18 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 40"/>
      <Unknown index="58" dependencies="1 2 3 4 5 6 7 8 9 10 11 18 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 40"/>
      <Unknown index="59" dependencies="1 2 3 4 5 6 7 8 9 10 11 18 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 40"/>
      <Unknown index="60" dependencies="1 2 3 4 5 6 7 8 9 10 11 18 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 40"/>
      <Unknown index="61" dependencies="1 2 3 4 5 6 7 8 9 10 11 18 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 40"/>
      <Unknown index="62" dependencies="1 2 3 4 5 6 7 8 9 10 11 18 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 40"/>
      <Unknown index="63" dependencies="1 2 3 4 5 6 7 8 9 10 11 18 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 40"/>
      <Unknown index="64" dependencies="1 2 3 4 5 6 7 8 9 10 11 18 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 40"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
