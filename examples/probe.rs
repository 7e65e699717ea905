use terrasim::scenario::Scenario;
use terrasim::sim::World;
fn main() {
    let p = std::env::args().nth(1).unwrap();
    let s = Scenario::load(std::path::Path::new(&p)).unwrap();
    let mut w = World::build(&s).unwrap();
    let t0 = std::time::Instant::now();
    for k in 0..s.ticks() {
        w.step().unwrap();
        if k % 500 == 0 {
            let (p, _) = w.root_pose(0);
            let v = w.robot_velocity(0);
            let o: Vec<String> = w.robots[0]
                .wheels
                .iter()
                .map(|x| {
                    format!(
                        "fz{:.2} s{:.3} fx{:.2} w{:.1}",
                        x.out.fz, x.out.slip, x.out.fx, x.out.omega
                    )
                })
                .collect();
            println!(
                "t={:.2} x={:.3} z={:.4} vx={:.3} piv={:?} {}",
                w.time(),
                p.x,
                p.z,
                v.x,
                w.pivot_angles(0),
                o.join(" | ")
            );
        }
    }
    println!("wall {:?} for {} s", t0.elapsed(), s.duration);
}
