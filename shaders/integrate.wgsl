// Twin of src/integrate/rk4.rs: one classic RK4 step, for the state (θ, ω) and for the state with
// its tangent vector (θ, ω, δθ, δω), as the increment (rk4_increment) or the stepped state
// (rk4_step, x plus the increment); and the compensated sum of src/integrate/compensated.rs. `cur`
// holds the coil current at the start, middle and end of the step (model.wgsl, current_stages),
// like model::field::Forced.

fn rk4_increment2(co: GpuCoeffs, x: vec2<f32>, h: f32, cur: vec3<f32>) -> vec2<f32> {
    let half = 0.5f * h;
    let sixth = h / 6.0f;
    let k1 = rhs(co, x, cur.x);
    let x2 = x + half * k1;
    let k2 = rhs(co, x2, cur.y);
    let x3 = x + half * k2;
    let k3 = rhs(co, x3, cur.y);
    let x4 = x + h * k3;
    let k4 = rhs(co, x4, cur.z);
    return sixth * (k1 + 2.0f * (k2 + k3) + k4);
}

fn rk4_increment4(co: GpuCoeffs, x: vec4<f32>, h: f32, cur: vec3<f32>) -> vec4<f32> {
    let half = 0.5f * h;
    let sixth = h / 6.0f;
    let k1 = rhs_with_tangent(co, x, cur.x);
    let x2 = x + half * k1;
    let k2 = rhs_with_tangent(co, x2, cur.y);
    let x3 = x + half * k2;
    let k3 = rhs_with_tangent(co, x3, cur.y);
    let x4 = x + h * k3;
    let k4 = rhs_with_tangent(co, x4, cur.z);
    return sixth * (k1 + 2.0f * (k2 + k3) + k4);
}

fn rk4_step2(co: GpuCoeffs, x: vec2<f32>, h: f32, cur: vec3<f32>) -> vec2<f32> {
    return x + rk4_increment2(co, x, h, cur);
}

fn rk4_step4(co: GpuCoeffs, x: vec4<f32>, h: f32, cur: vec3<f32>) -> vec4<f32> {
    return x + rk4_increment4(co, x, h, cur);
}

// compensated.rs, compensated_add: x + d with Kahan compensation `comp` (updated in place).
// `one` is 1.0 from the uniform (GpuJob::one): multiplying by a value the compiler cannot see
// keeps it from rewriting ((x + y) - x) - y as 0, which Mesa's NIR does to the plain formula.
fn compensated_add(x: vec2<f32>, d: vec2<f32>, comp: ptr<function, vec2<f32>>, one: f32) -> vec2<f32> {
    let y = d - *comp;
    let t = (x + y) * one;
    *comp = (t - x) - y;
    return t;
}
