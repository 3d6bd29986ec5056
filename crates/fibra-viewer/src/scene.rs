//! What the viewer shows: a model, a yarn setup, and the cloth built from both, off the UI
//! thread.
//!
//! How it works: a [`Model`] keeps a model's raw curves (so a yarn change rebuilds without
//! re-reading the file). [`build`] makes the [`Cloth`] and bakes (or fetches from the cache)
//! the core-fiber texture, exactly as `fibra render` does. The [`Worker`] runs [`Job`]s on one
//! background thread; when jobs pile up (a slider being dragged) it skips to the newest, and
//! [`Worker::poll`] hands back only the result of the newest job submitted. The GPU upload
//! (`YarnRenderer::new`) stays on the UI thread, which owns the GL context.

use crate::player::ClothSource;
use crate::ViewerError;
use fibra_gen::core_texture::{cached_core_texture, CoreTexture, CoreTextureOptions};
use fibra_gl::yarn_block::max_real_fibers_per_ply;
use fibra_model::cloth::{choose_yarn_radius, Cloth, ClothOptions};
use fibra_model::curve::Parameterization;
use fibra_model::YarnParams;
use glam::Vec3;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// A yarn-level model: raw curves and the axis that is up.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// For the title bar and messages.
    pub name: String,
    /// The file it came from (reload reads it again); `None` for built-in models.
    pub path: Option<PathBuf>,
    /// BCC `upDimension` (0 x, 1 y, 2 z).
    pub up_dimension: u8,
    /// `(closed, points)` per curve.
    pub curves: Vec<(bool, Vec<[f32; 3]>)>,
}

impl Model {
    /// Read a model file (.bcc or text curves).
    pub fn load(path: &Path) -> Result<Model, ViewerError> {
        let m = fibra_io::read_model(path)?;
        Ok(Model {
            name: path.file_name().map_or_else(
                || path.display().to_string(),
                |n| n.to_string_lossy().into(),
            ),
            path: Some(path.to_path_buf()),
            up_dimension: m.up_dimension,
            curves: m.curves.into_iter().map(|c| (c.closed, c.points)).collect(),
        })
    }

    /// The curves in the form the cloth builder takes.
    pub fn raw(&self) -> Vec<(bool, &[[f32; 3]])> {
        self.curves
            .iter()
            .map(|(closed, p)| (*closed, p.as_slice()))
            .collect()
    }
}

/// The yarn type and the cloth-level choices made with it.
#[derive(Clone, Debug, PartialEq)]
pub struct YarnSetup {
    pub params: YarnParams,
    /// Seed of every random draw.
    pub seed: u64,
    /// The yarn radius in world units from the command line; `None` estimates it.
    pub yarn_radius: Option<f32>,
    /// Multiplies the (given or estimated) yarn radius.
    pub radius_scale: f32,
    pub parameterization: Parameterization,
}

impl Default for YarnSetup {
    fn default() -> Self {
        YarnSetup {
            params: YarnParams::default(),
            seed: 1,
            yarn_radius: None,
            radius_scale: 1.0,
            parameterization: Parameterization::Uniform,
        }
    }
}

impl YarnSetup {
    /// Check the yarn type and the radius scale.
    pub fn check(&self) -> Result<(), ViewerError> {
        self.params.validate()?;
        if !(self.radius_scale.is_finite() && self.radius_scale > 0.0) {
            return Err(ViewerError::BadParam(format!(
                "yarn parameter `radius_scale` must be a positive number, got {}",
                self.radius_scale
            )));
        }
        Ok(())
    }

    /// The cloth options for `model`: the radius is scaled only when the scale is not 1, so an
    /// unscaled setup builds exactly the cloth `fibra render` builds.
    pub fn cloth_options(&self, model: &Model) -> ClothOptions {
        let yarn_radius = if self.radius_scale == 1.0 {
            self.yarn_radius
        } else {
            let (r, _) = choose_yarn_radius(&model.raw(), &self.params, self.yarn_radius);
            Some(r * self.radius_scale)
        };
        ClothOptions {
            seed: self.seed,
            yarn_radius,
            parameterization: self.parameterization,
        }
    }
}

/// A cloth ready to upload.
#[derive(Debug)]
pub struct Built {
    pub model: Arc<Model>,
    pub setup: YarnSetup,
    pub cloth: Cloth,
    pub core: Arc<CoreTexture>,
    /// The cloth's box, padded by the yarn radius.
    pub lo: Vec3,
    pub hi: Vec3,
    /// CPU time of the build.
    pub took: Duration,
    /// The animation frame this cloth is (`None`: a still model).
    pub frame: Option<u64>,
}

/// Build the cloth of `model` with `setup` and its core-fiber texture.
pub fn build(model: Arc<Model>, setup: &YarnSetup) -> Result<Built, ViewerError> {
    let start = Instant::now();
    setup.check()?;
    let cloth = Cloth::new(
        &model.raw(),
        setup.params.clone(),
        &setup.cloth_options(&model),
    )?;
    Ok(finish(model, setup, cloth, start, None))
}

/// The core texture and bounds of a built `cloth`.
fn finish(
    model: Arc<Model>,
    setup: &YarnSetup,
    cloth: Cloth,
    start: Instant,
    frame: Option<u64>,
) -> Built {
    let real = max_real_fibers_per_ply(cloth.params.ply_count, cloth.params.fibers_per_ply);
    let opts = CoreTextureOptions {
        first_inner: real,
        ..Default::default()
    };
    // The cache key must carry the seed the fiber table was drawn with.
    let core = cached_core_texture(&cloth.params, setup.seed, &cloth.table, &opts);
    let (lo, hi) = fibra_gl::frame::cloth_bounds(&cloth);
    Built {
        model,
        setup: setup.clone(),
        cloth,
        core,
        lo,
        hi,
        took: start.elapsed(),
        frame,
    }
}

/// An animation's frames: where they come from and the setup they are built with.
pub struct Frames {
    pub source: Mutex<Box<dyn ClothSource>>,
    /// The setup the source builds with; a panel change rebuilds its cloths with the new one.
    pub setup: YarnSetup,
}

impl std::fmt::Debug for Frames {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Frames")
            .field("setup", &self.setup)
            .finish()
    }
}

/// Build frame `index` of an animation with `setup`: the source's own cloth when `setup` is
/// the one it builds with (so the frame is exactly `fibra render`'s), else its control points
/// rebuilt with the panel's yarn (at the frame's yarn radius, scaled).
pub fn build_frame(
    model: Arc<Model>,
    frames: &Frames,
    index: u64,
    setup: &YarnSetup,
) -> Result<Built, ViewerError> {
    let start = Instant::now();
    setup.check()?;
    let cloth = frames
        .source
        .lock()
        .map_err(|_| ViewerError::WorkerGone)?
        .cloth(index)
        .map_err(|e| ViewerError::BadParam(format!("frame {index}: {e}")))?;
    let cloth = if *setup == frames.setup {
        cloth
    } else {
        let points: Vec<(bool, Vec<[f32; 3]>)> = cloth
            .curves
            .iter()
            .map(|c| (c.closed, c.points.iter().map(|p| p.to_array()).collect()))
            .collect();
        let raw: Vec<(bool, &[[f32; 3]])> =
            points.iter().map(|(c, p)| (*c, p.as_slice())).collect();
        let opts = ClothOptions {
            seed: setup.seed,
            yarn_radius: Some(setup.yarn_radius.unwrap_or(cloth.yarn_radius) * setup.radius_scale),
            parameterization: setup.parameterization,
        };
        Cloth::new(&raw, setup.params.clone(), &opts)?
    };
    Ok(finish(model, setup, cloth, start, Some(index)))
}

/// Work for the background thread.
#[derive(Debug)]
pub enum Job {
    /// Rebuild the cloth of a model already read.
    Build(Arc<Model>, YarnSetup),
    /// Read a model file, then build it.
    Load(PathBuf, YarnSetup),
    /// Build frame `index` of an animation of the model.
    Frame(Arc<Model>, Arc<Frames>, u64, YarnSetup),
}

fn run_job(job: Job) -> Result<Built, ViewerError> {
    match job {
        Job::Build(model, setup) => build(model, &setup),
        Job::Load(path, setup) => build(Arc::new(Model::load(&path)?), &setup),
        Job::Frame(model, frames, index, setup) => build_frame(model, &frames, index, &setup),
    }
}

type JobResult = (u64, Result<Built, ViewerError>);

/// One background thread that builds cloths; only the newest job's result comes back.
pub struct Worker {
    tx: Option<Sender<(u64, Job)>>,
    rx: Receiver<JobResult>,
    handle: Option<JoinHandle<()>>,
    submitted: u64,
    done: u64,
}

impl Worker {
    pub fn new() -> Worker {
        let (tx, jobs) = mpsc::channel::<(u64, Job)>();
        let (results, rx) = mpsc::channel();
        let handle = std::thread::spawn(move || {
            while let Ok(mut next) = jobs.recv() {
                // Skip to the newest job: older ones would be thrown away anyway.
                while let Ok(newer) = jobs.try_recv() {
                    next = newer;
                }
                let (id, job) = next;
                if results.send((id, run_job(job))).is_err() {
                    return;
                }
            }
        });
        Worker {
            tx: Some(tx),
            rx,
            handle: Some(handle),
            submitted: 0,
            done: 0,
        }
    }

    /// Queue a job; it supersedes every job queued before.
    pub fn submit(&mut self, job: Job) -> Result<(), ViewerError> {
        self.submitted += 1;
        let tx = self.tx.as_ref().ok_or(ViewerError::WorkerGone)?;
        tx.send((self.submitted, job))
            .map_err(|_| ViewerError::WorkerGone)
    }

    /// Whether the newest job is still running.
    pub fn busy(&self) -> bool {
        self.done < self.submitted
    }

    /// The newest job's result if it is ready (older results are dropped).
    pub fn poll(&mut self) -> Option<Result<Built, ViewerError>> {
        let mut out = None;
        loop {
            match self.rx.try_recv() {
                Ok((id, r)) => out = self.accept(id, r).or(out),
                Err(mpsc::TryRecvError::Empty) => return out,
                Err(mpsc::TryRecvError::Disconnected) => {
                    return out.or_else(|| self.gone());
                }
            }
        }
    }

    /// Wait for the newest job's result (`None` when nothing is pending).
    pub fn wait(&mut self) -> Option<Result<Built, ViewerError>> {
        while self.busy() {
            match self.rx.recv() {
                Ok((id, r)) => {
                    if let Some(r) = self.accept(id, r) {
                        return Some(r);
                    }
                }
                Err(_) => return self.gone(),
            }
        }
        None
    }

    fn accept(
        &mut self,
        id: u64,
        r: Result<Built, ViewerError>,
    ) -> Option<Result<Built, ViewerError>> {
        (id == self.submitted).then(|| {
            self.done = id;
            r
        })
    }

    fn gone(&mut self) -> Option<Result<Built, ViewerError>> {
        if self.busy() {
            self.done = self.submitted;
            Some(Err(ViewerError::WorkerGone))
        } else {
            None
        }
    }
}

impl Default for Worker {
    fn default() -> Self {
        Worker::new()
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        // Closing the job channel ends the thread's loop after its current job.
        self.tx = None;
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight_yarns() -> Arc<Model> {
        let curve = |x: f32| (false, (0..8).map(|i| [x, 0.0, i as f32 * 0.1]).collect());
        Arc::new(Model {
            name: "test".into(),
            path: None,
            up_dimension: 1,
            curves: vec![curve(0.0), curve(0.1), curve(0.2)],
        })
    }

    #[test]
    fn unscaled_setup_keeps_the_radius_choice_and_scaling_multiplies_it() {
        let m = straight_yarns();
        let mut s = YarnSetup::default();
        let base = build(m.clone(), &s).unwrap();
        assert_eq!(s.cloth_options(&m).yarn_radius, None);
        s.radius_scale = 2.0;
        let scaled = build(m, &s).unwrap();
        let ratio = scaled.cloth.yarn_radius / base.cloth.yarn_radius;
        assert!((ratio - 2.0).abs() < 1e-5, "{ratio}");
        assert!(scaled.hi.x - scaled.lo.x > base.hi.x - base.lo.x);
    }

    #[test]
    fn worker_returns_only_the_newest_result() {
        let m = straight_yarns();
        let mut w = Worker::new();
        assert!(!w.busy() && w.wait().is_none());
        for k in 1..=3 {
            let mut s = YarnSetup::default();
            s.params.ply_count = k;
            w.submit(Job::Build(m.clone(), s)).unwrap();
        }
        let built = w.wait().unwrap().unwrap();
        assert_eq!(built.setup.params.ply_count, 3);
        assert!(!w.busy() && w.poll().is_none());
    }

    #[test]
    fn worker_reports_a_missing_file() {
        let mut w = Worker::new();
        let path = PathBuf::from("/nonexistent/model.bcc");
        w.submit(Job::Load(path, YarnSetup::default())).unwrap();
        let e = w.wait().unwrap().unwrap_err().to_string();
        assert!(e.ends_with("/nonexistent/model.bcc"), "{e}");
    }
}
