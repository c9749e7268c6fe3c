// Twin of src/integrate/rk4.rs: one classic RK4 step, for the state (θ, ω) and for the state with
// its tangent vector (θ, ω, δθ, δω). `cur` holds the coil current at the start, middle and end of
// the step (model.wgsl, current_stages), like model::field::Forced.

fn rk4_step2(co: GpuCoeffs, x: vec2<f32>, h: f32, cur: vec3<f32>) -> vec2<f32> {
    let half = 0.5f * h;
    let sixth = h / 6.0f;
    let k1 = rhs(co, x, cur.x);
    let x2 = x + half * k1;
    let k2 = rhs(co, x2, cur.y);
    let x3 = x + half * k2;
    let k3 = rhs(co, x3, cur.y);
    let x4 = x + h * k3;
    let k4 = rhs(co, x4, cur.z);
    return x + sixth * (k1 + 2.0f * (k2 + k3) + k4);
}

fn rk4_step4(co: GpuCoeffs, x: vec4<f32>, h: f32, cur: vec3<f32>) -> vec4<f32> {
    let half = 0.5f * h;
    let sixth = h / 6.0f;
    let k1 = rhs_with_tangent(co, x, cur.x);
    let x2 = x + half * k1;
    let k2 = rhs_with_tangent(co, x2, cur.y);
    let x3 = x + half * k2;
    let k3 = rhs_with_tangent(co, x3, cur.y);
    let x4 = x + h * k3;
    let k4 = rhs_with_tangent(co, x4, cur.z);
    return x + sixth * (k1 + 2.0f * (k2 + k3) + k4);
}
