//! Diagnostic: run a scene and print link-length statistics of body 0 over time.
use ibsweep::body::BodyKind;
use ibsweep::scene::{build, scene};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = &args[0];
    let def = scene(name).unwrap();
    let mut p = def.defaults.clone();
    p.apply_text(&args[1..].to_vec()).unwrap();
    let mut b = build(name, &p).unwrap();
    let t_end = p.f64("t_end").unwrap();
    let every = (0.1 / b.sim.dt).round() as u64;
    let nsteps = (t_end / b.sim.dt).round() as u64;
    for s in 0..=nsteps {
        if s % every == 0 {
            let body = &b.sim.bodies[0];
            if let BodyKind::Filament(f) = &body.kind {
                let pts = &body.points;
                let l: Vec<f64> = pts
                    .windows(2)
                    .map(|w| {
                        ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt() / f.ds
                            - 1.0
                    })
                    .collect();
                let n = l.len();
                let mean = l.iter().sum::<f64>() / n as f64;
                // alternating (pairing) mode amplitude and smooth part
                let alt: f64 = l
                    .iter()
                    .enumerate()
                    .map(|(k, v)| if k % 2 == 0 { *v } else { -*v })
                    .sum::<f64>()
                    / n as f64;
                // DFT magnitude of deviations
                let mut spec = vec![];
                for m in 1..=n / 2 {
                    let (mut c, mut si) = (0.0, 0.0);
                    for (k, v) in l.iter().enumerate() {
                        let ph = 2.0 * std::f64::consts::PI * (m as f64) * (k as f64) / (n as f64);
                        c += (v - mean) * ph.cos();
                        si += (v - mean) * ph.sin();
                    }
                    spec.push(
                        ((c * c + si * si).sqrt() * 2.0 / n as f64 * 1000.0).round() / 1000.0,
                    );
                }
                let d = [pts[n][0] - pts[0][0], pts[n][1] - pts[0][1]];
                let th = d[1].atan2(d[0]).to_degrees();
                let maxe = l.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                let first: Vec<String> = l.iter().map(|v| format!("{:+.3}", v)).collect();
                println!(
                    "t={:.2} th={:7.2} mean={:+.4} max={:.4} alt={:+.4} spec={:?}",
                    b.sim.time(),
                    th,
                    mean,
                    maxe,
                    alt,
                    &spec[..spec.len().min(8)]
                );
                if args.iter().any(|a| a == "verbose=1") || s == nsteps {
                    println!("   links {}", first.join(" "));
                }
            }
        }
        if s < nsteps {
            b.sim.step().unwrap();
        }
    }
}
