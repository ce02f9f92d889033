//! The coefficients the paper publishes (Tables 2-4 of
//! `../shared/paper/source-paper.md`), for the side-by-side report.

/// One published power law `Y = a M^b` (M: support modulus, MPa).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PublishedFit {
    /// Case label, as in the paper's table.
    pub case: &'static str,
    /// Coefficient a.
    pub a: f64,
    /// Exponent b.
    pub b: f64,
}

/// Table 2: RD (mm/t) for the heavy (20 t) and light (4 t) car, dips 0/1/2 mm.
/// Keyed by (axle load t, dip depth mm).
pub const TABLE_2: [((f64, f64), PublishedFit); 6] = [
    (
        (20.0, 0.0),
        PublishedFit {
            case: "20 t, 0 mm",
            a: 1.258,
            b: -0.78,
        },
    ),
    (
        (20.0, 1.0),
        PublishedFit {
            case: "20 t, 1 mm",
            a: 1.039,
            b: -0.68,
        },
    ),
    (
        (20.0, 2.0),
        PublishedFit {
            case: "20 t, 2 mm",
            a: 0.928,
            b: -0.59,
        },
    ),
    (
        (4.0, 0.0),
        PublishedFit {
            case: "4 t, 0 mm",
            a: 1.257,
            b: -0.78,
        },
    ),
    (
        (4.0, 1.0),
        PublishedFit {
            case: "4 t, 1 mm",
            a: 0.885,
            b: -0.46,
        },
    ),
    (
        (4.0, 2.0),
        PublishedFit {
            case: "4 t, 2 mm",
            a: 1.022,
            b: -0.37,
        },
    ),
];

/// Tables 3 and 4: D (mm) with the thermal axial force. Keyed by the rail
/// temperature change in this program's sign (a drop gives tension).
pub const TABLES_3_4: [(f64, PublishedFit); 5] = [
    (
        0.0,
        PublishedFit {
            case: "0 C, 0 kN",
            a: 4.239,
            b: -1.01,
        },
    ),
    (
        -30.0,
        PublishedFit {
            case: "30 C, 509 kN tension",
            a: 4.205,
            b: -1.01,
        },
    ),
    (
        -60.0,
        PublishedFit {
            case: "60 C, 1020 kN tension",
            a: 4.171,
            b: -1.01,
        },
    ),
    (
        30.0,
        PublishedFit {
            case: "30 C, 509 kN compression",
            a: 4.275,
            b: -1.01,
        },
    ),
    (
        60.0,
        PublishedFit {
            case: "60 C, 1020 kN compression",
            a: 4.313,
            b: -1.02,
        },
    ),
];
