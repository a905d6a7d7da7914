//! The render session: validate, build, run the integrator on worker threads,
//! stream events to the caller's thread, and write the report.

pub mod analysis;
pub mod auto;
mod build_phase;
pub mod options;
pub mod registry;
pub mod session;

pub use crate::world::RenderScene;
pub use options::RenderOptions;
pub use registry::{MethodInfo, create, methods};

use crate::film::Film;
use crate::film::passes::PassLayout;
use crate::integrators::{Context, Event};
use crate::lpe::PassSet;
use crate::lpe::passes::COLOR_PASSES;
use crate::sampling::sampler::SamplerKind;
use crate::scene::Scene;
use crate::{Error, Result, alloc};
use serde_json::{Value, json};
use std::sync::atomic::AtomicBool;
use std::sync::mpsc;
use std::time::Instant;

/// What a render returns: crop-sized RGBA (rows top first), AOVs and the report.
pub struct RenderOutput {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<f32>,
    /// (name, channels, data)
    pub aovs: Vec<(String, usize, Vec<f32>)>,
    pub report: Value,
}

fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

/// A pixel's estimated rel_mse at which adaptive sampling stops it, when neither a threshold
/// nor a target error is given.
const DEFAULT_ADAPTIVE_THRESHOLD: f64 = 1e-3;

/// The report's `error_estimate`: the film's two-half variance estimate of
/// rel_mse, what it can see (`kind`), and its curve over the passes.
fn error_estimate_report(shared: Option<&str>, film: &Film, render_secs: f64) -> Value {
    let kind = if shared.is_some() {
        "variance only (biased method)"
    } else {
        "variance"
    };
    let mut curve: Vec<Value> = film
        .error_curve
        .iter()
        .map(|(t, spp, e)| json!([t, spp, e]))
        .collect();
    let rel_mse = film.error_estimate();
    if curve.is_empty() {
        let spp = film.min_samples().max(film.splat_spp);
        curve.push(json!([render_secs, spp, rel_mse]));
    }
    let mut out = json!({"rel_mse": rel_mse, "kind": kind, "curve": curve});
    if let Some(n) = shared {
        out["note"] = json!(n);
    }
    out
}

/// The warnings of a render: the scene description's ([`Scene::warnings`]) and what the
/// build found (no emitters; triangles removed in render space).
fn render_warnings(scene: &Scene, rs: &RenderScene) -> Vec<String> {
    let mut w = Vec::new();
    if rs.lights.is_empty() {
        w.push(
            "the scene has no lights, no emissive surfaces and no environment: the image will be black"
                .into(),
        );
    }
    let found = scene.warnings();
    if rs.degenerate_triangles > 0 && !found.iter().any(|m| m.contains("degenerate")) {
        // degenerate only once placed (f32 in render space)
        w.push(format!(
            "{} triangles are degenerate (zero area) in render space and were removed",
            rs.degenerate_triangles
        ));
    }
    w.extend(found);
    w
}

/// Render `scene`. `sink` runs on the calling thread for every event; when it
/// returns false the render is cancelled and returns what it has.
pub fn render(
    scene: &Scene,
    opts: &RenderOptions,
    sink: &mut dyn FnMut(Event) -> bool,
) -> Result<RenderOutput> {
    render_with(scene, opts, sink, &mut session::Kept::default())
}

/// [`render`] with what a [`session::Session`] keeps between renders (the meshes' BVHs,
/// caches); a default `kept` keeps nothing.
pub(crate) fn render_with(
    scene: &Scene,
    opts: &RenderOptions,
    sink: &mut dyn FnMut(Event) -> bool,
    kept: &mut session::Kept,
) -> Result<RenderOutput> {
    let t_start = Instant::now();
    alloc::reset_peak();
    let crop = opts.validate()?;
    let (common, method_settings) = opts.split_settings()?;
    // `auto` chooses after the scene analysis; every other id is checked before building
    let auto = opts.method == "auto";
    let early = if auto {
        None
    } else {
        Some(registry::create(&opts.method, &method_settings)?)
    };
    scene.validate()?;
    let memory = crate::budget::MemoryBudget::from_setting(common.max_memory as u64);
    let bvh = crate::geometry::accel::Accel::estimate_bytes(
        &scene.meshes,
        scene.instances.iter().map(|i| i.mesh),
    );
    let tris: usize = scene.meshes.iter().map(|m| m.indices.len()).sum();
    let how = format!("{tris} triangles");
    memory.check("the scene's BVH", bvh, &how, "simplify the scene")?;
    let n_passes = opts.lpes.len() as u64 + if opts.light_passes { 40 } else { 0 };
    let film_bytes = Film::estimate_bytes(crop.area() as u64, n_passes);
    let how = format!("{}x{} pixels", crop.w, crop.h);
    let what = "the film";
    memory.check(what, film_bytes + bvh, &how, "lower the image size")?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .map_err(|e| Error::Runtime(format!("cannot start {} threads: {e}", opts.threads)))?;
    let threads = pool.current_num_threads();

    // a session's flag: set from another thread, it cancels without waiting for an event
    let cancel: &AtomicBool = &kept.cancel;
    let t_build = Instant::now();
    let blas = kept.blas.as_deref();
    let rs = match build_phase::build_scene(scene, opts, &pool, blas, cancel, memory, sink) {
        Ok(rs) => rs,
        Err(e) if build_phase::was_cancelled(&e, cancel) => {
            let secs = t_build.elapsed().as_secs_f64();
            return Ok(build_phase::cancelled_output(opts, crop, secs));
        }
        Err(e) => return Err(e),
    };
    let build_secs = t_build.elapsed().as_secs_f64();
    let (method, integrator, auto_info) = match early {
        Some(i) => (opts.method.clone(), i, Value::Null),
        None => {
            let (id, why) = auto::choose(&rs);
            let i = registry::create(id, &method_settings)
                .map_err(|e| Error::Invalid(format!("-m auto chose '{id}' ({why}): {e}")))?;
            (id.to_string(), i, json!({"chosen": id, "why": why}))
        }
    };
    let mut warnings = render_warnings(scene, &rs);
    if method != "pt" && rs.has_catchers() {
        warnings.push(format!(
            "shadow catchers are rendered by pt only; '{method}' renders them as ordinary objects"
        ));
    }

    let pass_set =
        PassSet::new(opts.light_passes, opts.light_passes, &opts.lpes).map_err(Error::Invalid)?;
    if !pass_set.is_empty() && !integrator.writes_passes() {
        return Err(Error::Invalid(format!(
            "light passes are rendered by every method but ao (and pbgi in ao mode), not by '{method}'"
        )));
    }
    let (tx, rx) = mpsc::channel::<Event>();
    let mut film = Film::new(opts.width, opts.height, crop);
    if !pass_set.is_empty() {
        film.set_passes(PassLayout {
            names: pass_set.names.clone(),
            divide_by: pass_set
                .color
                .iter()
                .map(|c| c.map(|c| c.index()))
                .collect(),
            color_names: if pass_set.colors {
                COLOR_PASSES.iter().map(|s| s.to_string()).collect()
            } else {
                Vec::new()
            },
        });
    }
    let t_render = Instant::now();
    let ctx = Context {
        scene: &rs,
        spp: opts.spp,
        // the BVH build spent part of the time budget
        time: opts.time.map(|t| (t - build_secs).max(0.0)),
        seed: opts.seed,
        sampler: if common.sobol {
            SamplerKind::Sobol
        } else {
            SamplerKind::Independent
        },
        split_halves: common.sobol_halves,
        target_error: opts.target_error,
        adaptive: common.adaptive.then(|| {
            let t = if common.adaptive_threshold > 0.0 {
                common.adaptive_threshold
            } else {
                opts.target_error.unwrap_or(DEFAULT_ADAPTIVE_THRESHOLD)
            };
            (t, common.adaptive_min_spp as u32)
        }),
        passes: (!pass_set.is_empty()).then_some(&pass_set),
        tile_size: common.tile_size as u32,
        cancel,
        start: t_render,
        memory,
        events: tx,
        kept: Some(&kept.caches),
    };
    let result = std::thread::scope(|s| {
        let ctx = ctx;
        let film = &mut film;
        let integ = &integrator;
        let pool = &pool;
        let worker = s.spawn(move || {
            let r = pool.install(|| integ.render(&ctx, film));
            drop(ctx); // closes the channel
            r
        });
        // progress never goes back: the phases' ticks know only the time budget's share
        let mut last_fraction = 0.0f64;
        for mut ev in rx.iter() {
            if let Event::Progress { fraction, .. } = &mut ev {
                *fraction = fraction.max(last_fraction);
                last_fraction = *fraction;
            }
            if !sink(ev) {
                cancel.store(true, std::sync::atomic::Ordering::Relaxed);
            }
        }
        worker.join()
    });
    let stats = match result {
        Ok(r) => r?,
        Err(p) => {
            return Err(Error::Runtime(format!(
                "internal error in '{}': {}",
                method,
                panic_message(p)
            )));
        }
    };
    let render_secs = t_render.elapsed().as_secs_f64();
    let cancelled = cancel.load(std::sync::atomic::Ordering::Relaxed);
    let rgba = film.rgba();
    let mut aovs = vec![
        ("albedo".to_string(), 3, film.albedo_aov()),
        ("normal".to_string(), 3, film.normal_aov()),
        ("depth".to_string(), 1, film.depth_aov()),
        ("variance".to_string(), 3, film.variance_aov()),
    ];
    aovs.append(&mut film.extra_aovs);
    aovs.extend(film.pass_aovs());
    let total = t_start.elapsed().as_secs_f64();
    let error_estimate = error_estimate_report(integrator.shared_by_halves(), &film, render_secs);
    let mut settings = integrator.settings();
    if let Value::Object(m) = &mut settings {
        for (k, v) in common.to_json().as_object().unwrap() {
            m.insert(k.clone(), v.clone());
        }
    }
    let report = json!({
        "method": method,
        "auto": auto_info,
        "settings": settings,
        "scene": scene.info(),
        "analysis": rs.analysis(),
        "skipped": rs.skipped(),
        "size": [opts.width, opts.height],
        "crop": [crop.x, crop.y, crop.w, crop.h],
        "seed": opts.seed,
        "threads": threads,
        "spp": film.min_samples().max(film.splat_spp),
        "spp_max": film.max_samples().max(film.splat_spp),
        "passes": stats.passes,
        "seconds": {"build": build_secs, "render": render_secs, "total": total},
        "rays": {"total": stats.rays, "per_second": if render_secs > 0.0 { stats.rays as f64 / render_secs } else { 0.0 }},
        "memory_peak_bytes": alloc::peak_bytes(),
        "bad_samples": stats.bad_samples,
        "method_stats": Value::Object(stats.method.clone()),
        "cancelled": cancelled,
        "warnings": warnings,
        "error_estimate": error_estimate,
    });
    Ok(RenderOutput {
        width: crop.w,
        height: crop.h,
        rgba,
        aovs,
        report,
    })
}
