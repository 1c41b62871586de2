//! The prose of the FMU's `documentation/index.html` (the packager appends the variable table,
//! generated from [`crate::variables`]).

/// An HTML fragment.
pub const PROSE: &str = r#"
<h2>What the model is</h2>
<p>RingTire implements the nonlinear circular ring model with rotating effects of
T. D. Vu, D. Duhamel, Z. Abbadi, H.-P. Yin and A. Gaudin, <em>A nonlinear circular ring model with
rotating effects for tire vibrations</em> (Universit&eacute; Paris-Est, Laboratoire Navier, and PSA
Peugeot Citro&euml;n). The tread and belt are a Timoshenko ring (radius <code>R</code>, section
<code>thickness</code> &times; <code>width</code>) on radial and tangential springs (the sidewalls,
<code>kR</code>, <code>kTheta</code> per unit length of ring), inflated by a follower pressure, rotating
at <code>Omega</code> (Eulerian description: the loaded shape stands still while the material flows
through it) and pressed by the vehicle <code>load</code> at its base node.</p>
<p>At initialisation Newton's method (with load continuation) solves the nonlinear stationary state
(eq. 61 of the paper); its linearisation gives the mass, gyroscopic and stiffness matrices
M, C, K (eq. 75-81). Each communication step then advances the vibration M a + (C + D) v + K u = f
with an implicit Newmark (or generalised-alpha) integrator, D being Rayleigh damping
<code>alphaM</code> M + <code>betaK</code> K. The default discretisation (<code>scheme</code> = 1)
evaluates the section forces at the mid-points between nodes and is written so that all internal,
pressure and centripetal forces cancel over the ring: the stationary wheel-centre force equals
<code>load</code> to round-off and a tyre at rest stays at rest. <code>scheme</code> = 2 is the
paper's collocated scheme, which locks (frequencies too high) and is provided for comparison.</p>

<h2>Frames and signs</h2>
<ul>
<li>Vehicle frame: x forward, z up. The wheel rolls forward for <code>Omega</code> &gt; 0
(road speed <code>Omega</code> &middot; <code>R</code>).</li>
<li><code>hubFx</code>, <code>hubFz</code>: total force of the tyre on the wheel centre; at rest
<code>hubFz</code> = <code>load</code> and <code>hubFx</code> = 0.</li>
<li><code>baseFx</code>, <code>baseFz</code>: dynamic contact force applied to the base node on top of
the stationary load (an upward <code>baseFz</code> pushes the base towards the wheel centre).</li>
<li><code>hubX</code>, <code>hubZ</code>: displacement of the wheel centre from its stationary
position; it moves the far ends of all sidewall springs.</li>
<li><code>baseU</code>: radial displacement of the base node, positive outwards (downwards);
<code>baseW</code>: tangential displacement, positive along the material flow (backwards when rolling
forward). Both are totals (stationary + dynamic).</li>
</ul>

<h2>The tyre on a real road (contact = 3)</h2>
<p>With <code>contact</code> = 3 the ring touches the road along its footprint: a tread layer of
stiffness <code>kFootprint</code> and damping <code>cFootprint</code> per unit length of ring, sampled
at <code>contactPoints</code> points per element, pushing along the road's normal at the closest
point of the road's curve, never pulling, frictionless. The stationary state is solved on the road
under <code>load</code>; the road then passes under the wheel centre at <code>Omega</code> &middot;
<code>rollingRadius</code> (0: <code>R</code>), the wheel centre at road position 0 at the start time.
<code>road</code> chooses the road: 1 flat, 2 cleat, 3 (1 - cos) bump, 4 step, 5 sine, 6 ISO 8608
random (<code>roadHeight</code>, <code>roadFeatureLength</code>, <code>roadStart</code>,
<code>roadEdgeRadius</code>, <code>roadFade</code>, <code>roadClass</code>, <code>roadSeed</code>), 7 the
file <code>roadFile</code> (absolute, or relative to this FMU's <code>resources/</code> folder: a
two-column table s, z in m, or OpenCRG <code>.crg</code>, of which the ring, being 2-D, takes the height
along the reference line averaged over the tyre's <code>width</code>, the reference line taken as
straight), 8 fed by the master: before each step the master sets <code>roadZ</code> to the road height
<code>roadQueryX</code> ahead of the wheel centre, and the FMU remembers it as the road passes under the
footprint, joining the heights by their monotone cubic (communication steps up to 0.01 s). The road is read and sampled at initialisation only.
Two sample roads are in <code>resources/</code>: <code>cleat-road.crg</code> (10 x 20 mm cleats at 2 m
and 7 m) and <code>iso8608-class-b.crg</code> (100 m, class B). Outputs: <code>hubMy</code> (the moment
of the tyre on the rim about the axle, from the tangential sidewall springs), <code>loadedRadius</code>,
<code>deflection</code>, <code>contactLength</code>, <code>distance</code>.</p>

<h2>Inputs across a communication step</h2>
<p>FMI 2.0 timing: the value set before <code>fmi2DoStep(t, h)</code> is the input at <code>t</code>.
The outputs that depend on an input at once show it right after <code>fmi2SetReal</code>, as the
model structure declares: <code>hubFx</code>, <code>hubFz</code> and <code>energy</code> depend on
<code>hubX</code>, <code>hubZ</code> (the sidewall springs' far ends move with the wheel centre),
<code>contactForce</code> on <code>baseFz</code> and <code>roadZ</code>. A value that differs from the one
the FMU assumed at the end of the previous step is a jump at <code>t</code>: displacements are
continuous, velocities jump by the impulse of the dampers whose far ends jump, accelerations by the
change of force. Over the step an input follows the derivatives set with
<code>fmi2SetRealInputDerivatives</code> (<code>canInterpolateInputs</code>; orders 1 and 2, for the next
step only; without order 2 the change of the first derivatives since the previous point gives
it, except after a secant slope, whose line is followed), or else <code>inputExtrapolation</code>: 1 held
(no overshoot, phase lag omega h / 2), 2 linear through the last two values, 3 (default) the parabola
through the last three (phase within 0.3 degrees and amplitude within 0.2 % of the exact signal's
response at 350 Hz with h = 1e-4 s; a step in the input overshoots by 200 % over the next step, so
hold inputs with steps or give their derivatives). In co-simulation with a vehicle model the
default makes the coupling error third order in <code>h</code> and keeps even the undamped ring
stable. <code>fmi2GetRealOutputDerivatives</code> (order 1) gives the rates of <code>hubFx</code>,
<code>hubFz</code>, <code>baseU</code> and <code>baseW</code>. A step of <code>h</code> is split into
ceil(<code>h</code> / <code>maxStep</code>) equal internal steps; the effective matrix is factorised once
per internal step size and cached, so variable communication steps are cheap.</p>
<p>Every <code>h</code> &gt; 0 is accepted, down to the smallest positive double: each internal step
solves for the new acceleration, whose matrix tends to the mass matrix as the step shrinks, so a
step far below <code>maxStep</code> (such as the last step of 1e-14 s that floating-point master clocks
end runs with) changes nothing it should not. The dampers driven by an input (the sidewall dampers
<code>betaK</code> by <code>hubX</code>/<code>hubZ</code>, the contact damper <code>cContact</code> by
<code>roadZ</code>) act on the ring with their exact impulse, damping times the input's change, whatever
<code>h</code> is: an input that jumps at a communication point gives the velocity impulse it
physically is. The damper forces in the outputs and the contact's open/closed decision use the
input's rate on the path it follows.</p>

<h2>Validity range and recommended settings</h2>
<ul>
<li>Frequencies 0-400 Hz (the ring's in-plane modes; no cavity, rim, or out-of-plane modes).</li>
<li>Small vibrations about the stationary state (the dynamics are linearised); the stationary state
itself is geometrically nonlinear. The sidewall springs are linear (displacements small against
their length); states with displacements above R/2 are rejected.</li>
<li>Point contact at the base node: with <code>contact</code> = 1 (the paper's setting)
<code>baseFx</code>/<code>baseFz</code> are prescribed forces; with <code>contact</code> = 2 a unilateral
spring and damper (<code>kContact</code>, <code>cContact</code>) join the base node to the road height
<code>roadZ</code> (no enveloping of the road by a contact patch: a short obstacle acts at one point).
The contact force cannot pull: when it would, the tyre lifts off (<code>contactForce</code> = 0) and lands
again when the base meets the road.</li>
<li><code>nodes</code> = 128 resolves the modes below 700 Hz within 0.5 %; the default
<code>maxStep</code> = 1e-4 s gives a period error of (2 &pi; f maxStep)<sup>2</sup>/12, 0.5 % at
400 Hz. The time step is unconditionally stable (1e-3 s steps stay bounded).</li>
<li>The paper's model has no damping. The FMU defaults to light Rayleigh damping,
<code>alphaM</code> = 10 1/s and <code>betaK</code> = 2e-5 s (about 1.5 % of critical at 150 Hz, and strong
damping of the grid-scale modes): in a co-simulation the coupling delay of one communication step
feeds energy into the undamped ring modes, and an undamped tyre coupled to a quarter car grows
unstable at 1e-4 s steps. Set both to 0 to reproduce the paper's (frequency-domain) results; the
generalised-alpha integrator (<code>integrator</code> = 2) adds numerical damping of the highest
modes only.</li>
<li><code>verticalStiffness</code> and <code>longitudinalStiffness</code> are the static stiffnesses
at the contact point of the loaded, rotating tyre with the wheel centre held.</li>
</ul>

<h2>How to cite</h2>
<p>Please cite the model's paper: T. D. Vu, D. Duhamel, Z. Abbadi, H.-P. Yin, A. Gaudin,
"A nonlinear circular ring model with rotating effects for tire vibrations", and RingTire as the
implementation.</p>
"#;
