//! The BVH traversal (own traversal over obvhs's CwBvh layout, 4-wide
//! triangle packets) against a brute-force loop over every triangle with the
//! scalar watertight test: the same closest t to the bit, the same occlusion
//! answers, for baked meshes and for instances (two-level), including rays
//! with zero and −0.0 direction components and rays aimed at shared vertices.

use glam::{DMat4, DQuat, DVec3, Vec2, Vec3, Vec3A};
use penumbra::geometry::accel::{Accel, RenderInstance};
use penumbra::geometry::triangle::{ShearedRay, intersect};
use penumbra::sampling::hash::Pcg32;
use penumbra::sampling::warp;
use penumbra::scene::Mesh;

/// Random triangles in [-1, 1]^3 plus a 12×12 grid of quads at z = 0.3 (shared edges).
fn soup(n: usize, seed: u64) -> Mesh {
    let mut rng = Pcg32::new(seed, 3);
    let mut p = Vec::new();
    let mut idx = Vec::new();
    for _ in 0..n {
        let c = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
        for _ in 0..3 {
            let v = c + (Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5) * 0.3;
            idx.push((p.len() / 3) as u32);
            p.extend([v.x, v.y, v.z]);
        }
    }
    let base = (p.len() / 3) as u32;
    let g = 12u32;
    for j in 0..=g {
        for i in 0..=g {
            p.extend([i as f32 / g as f32 - 0.5, j as f32 / g as f32 - 0.5, 0.3]);
        }
    }
    for j in 0..g {
        for i in 0..g {
            let a = base + j * (g + 1) + i;
            idx.extend([a, a + 1, a + g + 2, a, a + g + 2, a + g + 1]);
        }
    }
    Mesh::new("soup", &p, &idx, None, None, None).unwrap()
}

fn tri(m: &Mesh, t: usize) -> [Vec3A; 3] {
    m.indices[t].map(|i| Vec3A::from(m.positions[i as usize]))
}

/// Closest (t, instance, prim) by testing every triangle of every instance.
fn brute(accel: &Accel, mesh: &Mesh, o: Vec3, d: Vec3) -> Option<(f32, u32, u32)> {
    let mut best: Option<(f32, u32, u32)> = None;
    for (ii, inst) in accel.instances.iter().enumerate() {
        let (lo, ld) = if accel.shared_instances() > 0 {
            let lo = inst.to_local.transform_point3a(Vec3A::from(o));
            (lo, inst.to_local.transform_vector3a(Vec3A::from(d)))
        } else {
            (Vec3A::from(o), Vec3A::from(d))
        };
        let sr = ShearedRay::new(lo, ld + Vec3A::ZERO);
        for t in 0..mesh.indices.len() {
            let [a, b, c] = if accel.shared_instances() > 0 {
                tri(mesh, t)
            } else {
                tri(mesh, t).map(|v| inst.to_render.transform_point3a(v))
            };
            let tmax = best.map_or(f32::INFINITY, |b| b.0);
            if let Some(h) = intersect(&sr, a, b, c, 0.0, tmax) {
                best = Some((h.t, ii as u32, t as u32));
            }
        }
    }
    best
}

fn rays(n: usize, grid_targets: bool) -> Vec<(Vec3, Vec3)> {
    let mut rng = Pcg32::new(7, 11);
    let mut out = Vec::new();
    for k in 0..n {
        let o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.4 - 1.2;
        let mut d = warp::uniform_sphere(Vec2::new(rng.next_f32(), rng.next_f32()));
        match k % 8 {
            // zero and negative-zero components
            0 => d = Vec3::new(0.0, -0.0, if d.z < 0.0 { -1.0 } else { 1.0 }),
            1 => d = Vec3::new(d.x, 0.0, d.z).normalize(),
            2 => d = Vec3::new(-0.0, d.y, d.z).normalize(),
            3 if grid_targets => {
                // exactly at a shared grid vertex
                let (i, j) = (rng.next_u32() % 13, rng.next_u32() % 13);
                let target = Vec3::new(i as f32 / 12.0 - 0.5, j as f32 / 12.0 - 0.5, 0.3);
                d = target - o;
            }
            _ => {}
        }
        out.push((o, d));
    }
    out
}

fn check(accel: &Accel, mesh: &Mesh, label: &str) {
    let mut hits = 0;
    for (o, d) in rays(20_000, accel.shared_instances() == 0) {
        let want = brute(accel, mesh, o, d);
        let got = accel.intersect(o, d, f32::INFINITY);
        match (want, got) {
            (None, None) => {}
            (Some(w), Some(g)) => {
                hits += 1;
                assert_eq!(
                    w.0.to_bits(),
                    g.t.to_bits(),
                    "{label}: ray {o} {d}: t {} against brute force {}",
                    g.t,
                    w.0
                );
                if (w.1, w.2) != (g.instance, g.prim) {
                    // a tie: the other triangle must give the same t
                    let other = brute_one(accel, mesh, o, d, g.instance, g.prim);
                    assert_eq!(other.map(f32::to_bits), Some(w.0.to_bits()), "{label}");
                }
            }
            (w, g) => panic!("{label}: ray {o} {d}: brute force {w:?}, BVH {g:?}"),
        }
        assert_eq!(
            accel.occluded(o, d, f32::INFINITY),
            want.is_some(),
            "{label}: occlusion of ray {o} {d}"
        );
        if let Some(w) = want {
            // a segment ending just before the first hit is free
            assert!(!accel.occluded(o, d, w.0 * 0.999), "{label}: ray {o} {d}");
        }
    }
    assert!(hits > 5_000, "{label}: only {hits} hits");
}

fn brute_one(accel: &Accel, mesh: &Mesh, o: Vec3, d: Vec3, ii: u32, t: u32) -> Option<f32> {
    let inst = &accel.instances[ii as usize];
    let shared = accel.shared_instances() > 0;
    let (lo, ld) = if shared {
        (
            inst.to_local.transform_point3a(Vec3A::from(o)),
            inst.to_local.transform_vector3a(Vec3A::from(d)),
        )
    } else {
        (Vec3A::from(o), Vec3A::from(d))
    };
    let [a, b, c] = if shared {
        tri(mesh, t as usize)
    } else {
        tri(mesh, t as usize).map(|v| inst.to_render.transform_point3a(v))
    };
    intersect(
        &ShearedRay::new(lo, ld + Vec3A::ZERO),
        a,
        b,
        c,
        0.0,
        f32::INFINITY,
    )
    .map(|h| h.t)
}

#[test]
fn baked_mesh_matches_brute_force() {
    let mesh = soup(3000, 5);
    let accel = Accel::new(
        std::slice::from_ref(&mesh),
        vec![RenderInstance::new(0, DMat4::IDENTITY, DVec3::ZERO)],
    );
    assert_eq!(accel.shared_instances(), 0);
    check(&accel, &mesh, "baked");
}

#[test]
fn instanced_mesh_matches_brute_force() {
    let mesh = soup(1500, 9);
    let tf = [
        DMat4::IDENTITY,
        DMat4::from_scale_rotation_translation(
            DVec3::splat(0.7),
            DQuat::from_rotation_y(0.6),
            DVec3::new(0.3, -0.2, 0.1),
        ),
        DMat4::from_translation(DVec3::new(-0.5, 0.4, 0.6)),
    ];
    let inst = tf
        .iter()
        .map(|t| RenderInstance::new(0, *t, DVec3::ZERO))
        .collect();
    let accel = Accel::new(std::slice::from_ref(&mesh), inst);
    assert_eq!(accel.shared_instances(), 3);
    check(&accel, &mesh, "instanced");
}

/// Many rotated, scaled instances: several share a TLAS leaf, which enters
/// them nearest first by their own (tight) boxes and skips those the ray
/// misses; the answers must still be brute force's.
#[test]
fn many_rotated_instances_match_brute_force() {
    let mesh = soup(200, 13);
    let mut inst = Vec::new();
    for k in 0..27 {
        let (i, j, l) = (k % 3, k / 3 % 3, k / 9);
        let c = DVec3::new(i as f64 - 1.0, j as f64 - 1.0, l as f64 - 1.0) * 0.8;
        let q = DQuat::from_euler(glam::EulerRot::XYZ, 0.7 * k as f64, 0.3 * k as f64, 1.1);
        let t = DMat4::from_scale_rotation_translation(DVec3::splat(0.35), q, c);
        inst.push(RenderInstance::new(0, t, DVec3::ZERO));
    }
    let accel = Accel::new(std::slice::from_ref(&mesh), inst);
    assert_eq!(accel.shared_instances(), 27);
    check(&accel, &mesh, "27 rotated instances");
}

/// The BVH build runs in parallel (obvhs's `parallel` feature: chunked PLOC, rdst radix
/// sort, parallel reinsertion search): the BVH must be the same node for node for any
/// thread count, or ties at shared edges (and so images) would depend on it. 600k
/// triangles so every parallel path of the builder is taken (its thresholds are 100k-500k),
/// with every triangle twice (equal Morton codes: the unstable sorts' ties) and a grid
/// (equal costs).
#[test]
fn bvh_is_the_same_for_any_thread_count() {
    let base = soup(220_000, 11);
    let mut p: Vec<f32> = base
        .positions
        .iter()
        .flat_map(|v| [v.x, v.y, v.z])
        .collect();
    let nv = base.positions.len() as u32;
    p.extend_from_within(..);
    let mut idx: Vec<u32> = base.indices.iter().flatten().copied().collect();
    let twice: Vec<u32> = idx.iter().map(|i| i + nv).collect();
    idx.extend(twice);
    let g = 300u32;
    let gb = (p.len() / 3) as u32;
    for j in 0..=g {
        for i in 0..=g {
            p.extend([i as f32 / g as f32 - 0.5, 0.1, j as f32 / g as f32 - 0.5]);
        }
    }
    for j in 0..g {
        for i in 0..g {
            let a = gb + j * (g + 1) + i;
            idx.extend([a, a + 1, a + g + 2, a, a + g + 2, a + g + 1]);
        }
    }
    let mesh = Mesh::new("twice", &p, &idx, None, None, None).unwrap();
    assert!(mesh.indices.len() > 600_000);
    let build = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            Accel::new(
                std::slice::from_ref(&mesh),
                vec![RenderInstance::new(0, DMat4::IDENTITY, DVec3::ZERO)],
            )
        })
    };
    let one = build(1);
    for threads in [2, 3, 8] {
        assert!(
            one.same_layout(&build(threads)),
            "BVH built with {threads} threads differs from the 1-thread one"
        );
    }
}
