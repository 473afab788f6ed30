fn main() {
    let mut s = gelcrawl::scenario::Scenario::embedded_default();
    let args: Vec<String> = std::env::args().collect();
    if args.len() > 1 {
        s.numerics.elements = args[1].parse().unwrap();
    }
    if args.len() > 2 {
        if let gelcrawl::scenario::FrictionLaw::Ratchet {
            ref mut s_over_w, ..
        } = s.friction.law
        {
            *s_over_w = args[2].parse().unwrap();
        }
    }
    let mut obs = |_e: &gelcrawl::simulate::StepEvent| -> Result<(), String> { Ok(()) };
    let r = gelcrawl::simulate::run(&s, &mut obs, &|| false);
    match r {
        Ok(r) => {
            for c in &r.cycles {
                println!("{:?}", c);
            }
            println!(
                "mean {:?} steady {:?} locked {} {:?}",
                r.mean_step_m, r.mean_step_steady_m, r.locked, r.locking
            );
            println!("{:?}", r.solver);
        }
        Err(e) => println!("ERR {e}"),
    }
}
