//! No GPU needed: every kernel's full source (constants + common.wgsl + kernel) parses and
//! validates with naga, and the WGSL structs have exactly the offsets and sizes of their
//! `#[repr(C)]` Rust mirrors.

use std::mem::{offset_of, size_of};
use wsmap::backend::gpu::layout::*;

fn module(k: Kernel) -> naga::Module {
    let src = shader_source(k);
    let m = naga::front::wgsl::parse_str(&src)
        .unwrap_or_else(|e| panic!("{}: {}", k.file(), e.emit_to_string(&src)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&m)
    .unwrap_or_else(|e| panic!("{}: {e:?}", k.file()));
    m
}

/// (member name, offset) pairs and the size of the WGSL struct `name`.
fn wgsl_struct(m: &naga::Module, name: &str) -> (Vec<(String, u32)>, u32) {
    for (_, ty) in m.types.iter() {
        if ty.name.as_deref() == Some(name) {
            if let naga::TypeInner::Struct { members, span } = &ty.inner {
                return (
                    members
                        .iter()
                        .map(|mm| (mm.name.clone().unwrap(), mm.offset))
                        .collect(),
                    *span,
                );
            }
        }
    }
    panic!("struct {name} not found");
}

macro_rules! check_layout {
    ($module:expr, $wgsl:literal, $rust:ty, [$($field:ident),* $(,)?]) => {{
        let (members, span) = wgsl_struct($module, $wgsl);
        let rust: Vec<(String, u32)> = vec![$((stringify!($field).to_string(), offset_of!($rust, $field) as u32)),*];
        assert_eq!(members, rust, "{} vs {}", $wgsl, stringify!($rust));
        assert_eq!(span as usize, size_of::<$rust>(), "size of {}", $wgsl);
    }};
}

#[test]
fn every_kernel_parses_and_validates() {
    for k in Kernel::ALL {
        module(k);
    }
}

#[test]
fn shared_structs_match_their_rust_mirrors() {
    let m = module(Kernel::Reduce);
    check_layout!(
        &m,
        "Params",
        GpuParams,
        [
            winch0,
            winch1,
            winch2,
            grid_origin,
            grid_step,
            grid_dims,
            mask_cylinder,
            anchor_sum,
            gravity,
            mass,
            rod_length,
            swing_cos,
            compression_limit,
            accel,
            fmin,
            fmax,
            inf,
            has_fmax,
            n_poses,
            n_candidates,
            n_dirs,
            exact_dirs,
            pose_offset,
            n_geometries,
        ]
    );
    check_layout!(
        &m,
        "PoseTerms",
        GpuPoseTerms,
        [leg, len, share, weight, lo, hi, inv_lo, inv_hi, flags, pad0]
    );
    check_layout!(&m, "Candidate", GpuCandidate, [k, ls, geometry, pad0]);
    check_layout!(
        &m,
        "EvalOut",
        GpuEvalOut,
        [
            t_lo,
            t_hi,
            t_min,
            t_max,
            t_rest_min,
            accel_max,
            spring_force,
            flags
        ]
    );
    check_layout!(
        &m,
        "ReducePartial",
        GpuReducePartial,
        [
            t_min,
            t_min_at,
            t_max,
            t_max_at,
            accel_min,
            accel_min_at,
            n_masked,
            n_reachable,
            n_feasible,
            n_singular,
            pad0,
            pad1,
        ]
    );
    let c = module(Kernel::Cables);
    check_layout!(&c, "CableInfo", GpuCableInfo, [n_cables, leg, pad0, pad1]);
    check_layout!(
        &c,
        "CableOut",
        GpuCableOut,
        [accel_max, facet, flags, rest_accel]
    );
    let s = module(Kernel::Spatial);
    check_layout!(
        &s,
        "SpatialInfo",
        GpuSpatialInfo,
        [n_cables, per_point, pad0, pad1, com, inertia0, inertia1, inertia2, angular]
    );
    check_layout!(&s, "Rotation", GpuRotation, [r0, r1, r2]);
    check_layout!(
        &s,
        "SpatialOut",
        GpuCableOut,
        [accel_max, facet, flags, rest_accel]
    );
    check_layout!(
        &module(Kernel::KBounds),
        "KPartial",
        GpuKPartial,
        [lo, lo_at, hi, hi_at, never_at, n_masked, strict, pad0]
    );
}

#[test]
fn constants_come_from_rust() {
    let c = constants_wgsl();
    assert!(c.contains(&format!("const WG: u32 = {WG}u;")));
    assert!(c.contains("const DET_EPS: f32 = 1e-9;"), "{c}");
    assert!(!COMMON_WGSL.contains("const WG"), "WG must come from Rust");
}
