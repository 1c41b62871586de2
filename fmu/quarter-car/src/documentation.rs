//! The prose of the QuarterCar FMU's `documentation/index.html`.

/// An HTML fragment.
pub const PROSE: &str = r#"
<h2>What the model is</h2>
<p>A quarter car about its static equilibrium, the usual co-simulation partner of the RingTire
tyre: the body share of one corner (<code>ms</code>) on the suspension spring and damper
(<code>ks</code>, <code>cs</code>) above the unsprung mass (<code>mu</code>: wheel and axle, without the
tyre ring, which RingTire carries), driven by the tyre's vertical force on the wheel centre:</p>
<pre>
ms zs'' + cs (zs' - zu') + ks (zs - zu) = 0
mu zu'' + cs (zu' - zs') + ks (zu - zs) = hubFz - (ms + mu) g
</pre>
<p><code>bodyZ</code> = zs and <code>hubZ</code> = zu are displacements from static equilibrium, where
<code>hubFz</code> = (ms + mu) g (the calculated parameter <code>staticHubFz</code>; with the defaults,
250 kg, it equals RingTire's default <code>load</code>).</p>
<h2>Coupling with RingTire</h2>
<p>Set RingTire's <code>contact</code> = 2 (road contact), feed the road height under the contact point
to RingTire.<code>roadZ</code>, and connect RingTire.<code>hubFz</code> to QuarterCar.<code>hubFz</code> and
QuarterCar.<code>hubZ</code> to RingTire.<code>hubZ</code>. QuarterCar's outputs depend on no input at once
(the wheel's mass is between); RingTire's <code>hubFz</code> depends on its <code>hubZ</code>, so a master
sets the tyre's <code>hubZ</code> at <code>t</code> first and reads its <code>hubFz</code> for the car: the loop
has no algebraic part. Both FMUs follow FMI 2.0 timing: the value set before
<code>fmi2DoStep(t, h)</code> is the input at <code>t</code>, continued over the step by the derivatives set
with <code>fmi2SetRealInputDerivatives</code> or by <code>inputExtrapolation</code> (default 3, the parabola
through the last three values; 1 holds, 2 is linear). With the default the coupling error is third
order in the communication step (0.04 % of the peak wheel-centre force over the history of a 10 mm
bump at 100 rad/s with 1e-4 s Jacobi steps, 0.008 % with derivatives) and an undamped tyre ring
stays stable. <code>fmi2GetRealOutputDerivatives</code> (order 1) gives the velocities of
<code>hubZ</code>, <code>bodyZ</code> and <code>suspensionTravel</code>.
The integrator is the trapezoidal rule (unconditionally stable), with internal steps of at most
<code>maxStep</code>, taken in acceleration form: every <code>h</code> &gt; 0 is accepted, down to the
smallest positive double, and a step far below <code>maxStep</code> changes nothing it should not.</p>
"#;
