use paneling::clock::Stopwatch;
use paneling::problem::Problem;
use paneling::solve::{depot, stages, NoProgress};
fn main() {
    for name in ["facade", "library"] {
        let p = paneling::datasets::generate(name).unwrap().to_project();
        let t = Stopwatch::start();
        let problem = Problem::from_project(&p).unwrap();
        let load = t.seconds();
        let settings = depot::DepotSettings::default();
        let types = depot::enabled_types(&problem);
        let t = Stopwatch::start();
        let job = stages::Job::Fits { types: types.clone(), segments: (0..problem.layout.faces.len()).collect() };
        let stages::Done::Fits(fits) = job.run_range(&problem, None, 0..job.len()).unwrap() else { panic!() };
        let f = t.seconds();
        let t = Stopwatch::start();
        let (bytes, _) = stages::Context::encode(&types, &fits);
        let enc = t.seconds();
        let t = Stopwatch::start();
        let prep = depot::Prepared::assemble(&problem, types.clone(), fits.clone(), settings.share);
        let asm = t.seconds();
        let t = Stopwatch::start();
        let _wide = prep.with_share(&problem, 0.8);
        let ws = t.seconds();
        println!("{name}: load {load:.3} fits {f:.3} encode {enc:.3} ({} bytes) assemble {asm:.3} with_share {ws:.3}", bytes.len());
    }
}
