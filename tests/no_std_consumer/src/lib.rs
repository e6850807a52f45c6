//! A `#![no_std]` consumer of the generated models (see Cargo.toml for why it is a staticlib).
#![no_std]

use iqv_models::planar2::Planar2;
use iqv_runtime::nalgebra::Vector2;
use iqv_runtime::{Dynamics, ForwardDynamics};

/// Inverse dynamics of the planar arm, callable from C on a microcontroller.
#[no_mangle]
pub extern "C" fn planar2_torque(q: *const f64, qd: *const f64, qdd: *const f64, tau: *mut f64) {
    // SAFETY-free shim: copy in and out through slices the caller guarantees to be 2 long.
    let read = |p: *const f64| -> Vector2<f64> {
        // Reading through a raw pointer needs `unsafe`; keep it in one audited place.
        let s = unsafe { core::slice::from_raw_parts(p, 2) };
        Vector2::new(s[0], s[1])
    };
    let arm = Planar2::default();
    let out = arm.inverse_dynamics(&read(q), &read(qd), &read(qdd));
    let t = unsafe { core::slice::from_raw_parts_mut(tau, 2) };
    t[0] = out[0];
    t[1] = out[1];
}

/// Forward dynamics of the planar arm (the generated `LᵀDL`): returns 0, or `1 + joint` of the
/// pivot that failed (a massless link), leaving `qdd` unwritten.
#[no_mangle]
pub extern "C" fn planar2_acceleration(
    q: *const f64,
    qd: *const f64,
    tau: *const f64,
    qdd: *mut f64,
) -> i32 {
    let read = |p: *const f64| -> Vector2<f64> {
        let s = unsafe { core::slice::from_raw_parts(p, 2) };
        Vector2::new(s[0], s[1])
    };
    let arm = Planar2::default();
    let mut out = Vector2::zeros();
    match arm.forward_dynamics_into(&read(q), &read(qd), &read(tau), &mut out) {
        Ok(()) => {
            let a = unsafe { core::slice::from_raw_parts_mut(qdd, 2) };
            a[0] = out[0];
            a[1] = out[1];
            0
        }
        Err(e) => 1 + e.joint as i32,
    }
}

/// Inverse dynamics of the planar arm in single precision (`iqv_models::f32`, `libm`'s `f32`
/// math): the path for an FPU without `f64`.
#[no_mangle]
pub extern "C" fn planar2_torque_f32(
    q: *const f32,
    qd: *const f32,
    qdd: *const f32,
    tau: *mut f32,
) {
    let read = |p: *const f32| -> Vector2<f32> {
        let s = unsafe { core::slice::from_raw_parts(p, 2) };
        Vector2::new(s[0], s[1])
    };
    let arm = iqv_models::f32::planar2::Planar2::default();
    let out = arm.inverse_dynamics(&read(q), &read(qd), &read(qdd));
    let t = unsafe { core::slice::from_raw_parts_mut(tau, 2) };
    t[0] = out[0];
    t[1] = out[1];
}

/// Forward dynamics of the planar arm in single precision (the generated `f32` `LᵀDL`): as
/// [`planar2_acceleration`], 0 or `1 + joint` of the failed pivot.
#[no_mangle]
pub extern "C" fn planar2_acceleration_f32(
    q: *const f32,
    qd: *const f32,
    tau: *const f32,
    qdd: *mut f32,
) -> i32 {
    let read = |p: *const f32| -> Vector2<f32> {
        let s = unsafe { core::slice::from_raw_parts(p, 2) };
        Vector2::new(s[0], s[1])
    };
    let arm = iqv_models::f32::planar2::Planar2::default();
    let mut out = Vector2::zeros();
    match arm.forward_dynamics_into(&read(q), &read(qd), &read(tau), &mut out) {
        Ok(()) => {
            let a = unsafe { core::slice::from_raw_parts_mut(qdd, 2) };
            a[0] = out[0];
            a[1] = out[1];
            0
        }
        Err(e) => 1 + e.joint as i32,
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}
