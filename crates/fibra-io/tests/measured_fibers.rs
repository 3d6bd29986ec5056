//! fibra-model's built-in measured fiber table is the shared data's `fiber_parameters.csv`,
//! row for row and number for number.
#![allow(clippy::unwrap_used)]

use fibra_model::material::MEASURED;

#[test]
fn the_built_in_fiber_table_is_the_measured_csv() {
    let Some(path) = fibra_testdata::data_file("yarn_params/neuralyarn/fiber_parameters.csv")
    else {
        return;
    };
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines.next().unwrap().split(',').map(str::trim).collect();
    assert_eq!(
        header,
        [
            "name", "N", "Rho", "Alpha", "R_r", "R_g", "R_b", "TT_r", "TT_g", "TT_b", "R_long",
            "TT_long", "TT_azim"
        ]
    );
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(|t| t.trim().to_string()).collect())
        .collect();
    assert_eq!(rows.len(), MEASURED.len());
    for (r, m) in rows.iter().zip(&MEASURED) {
        let f = |i: usize| r[i].parse::<f32>().unwrap();
        assert_eq!(r[0], m.name);
        assert_eq!(r[1].parse::<u32>().unwrap(), m.n, "{}", m.name);
        assert_eq!([f(2), f(3)], [m.rho, m.alpha], "{}", m.name);
        assert_eq!([f(4), f(5), f(6)], m.r, "{}", m.name);
        assert_eq!([f(7), f(8), f(9)], m.tt, "{}", m.name);
        assert_eq!(
            [f(10), f(11), f(12)],
            [m.r_long_deg, m.tt_long_deg, m.tt_azim_deg],
            "{}",
            m.name
        );
    }
}
