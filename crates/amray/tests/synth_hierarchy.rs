//! The synthetic presets' hierarchies: patch counts near the paper's, determinism,
//! structure (nesting with a margin, alignment, mixed ratios), and the report.

use amray::hierarchy::BoxIndex;
use amray::synth::{Preset, SynthOptions};
use amray::{Error, Hierarchy, IBox};

/// The paper's patch counts for data1, data2 and data3.
const PAPER_PATCHES: [usize; 3] = [65, 670, 4100];

fn boxes(h: &Hierarchy) -> Vec<Vec<IBox>> {
    h.levels()
        .iter()
        .map(|l| l.patches().iter().map(|p| p.bx).collect())
        .collect()
}

#[test]
fn presets_match_paper_patch_counts() {
    for (p, want) in Preset::ALL.into_iter().zip(PAPER_PATCHES) {
        let (h, report) = p.generate_with_report(&SynthOptions::default()).unwrap();
        let got = h.num_patches();
        let off = got as f64 / want as f64 - 1.0;
        assert!(
            off.abs() <= 0.15,
            "{p}: {got} patches, paper {want}\n{report}"
        );
        assert_eq!(report.total_patches(), got);
        assert_eq!(report.levels.len(), h.levels().len());
        for (l, r) in report.levels.iter().enumerate() {
            assert_eq!(r.patches, h.levels()[l].patches().len());
            assert_eq!(r.cells, h.levels()[l].num_cells());
        }
        assert!(
            h.levels().len() >= 5,
            "{p}: only {} levels",
            h.levels().len()
        );
    }
}

#[test]
fn report_efficiencies_are_consistent() {
    let (h, report) = Preset::Data2
        .generate_with_report(&SynthOptions::default())
        .unwrap();
    let last = report.levels.len() - 1;
    for (l, r) in report.levels.iter().enumerate() {
        if l == last {
            assert_eq!((r.flagged, r.efficiency), (0, None));
            continue;
        }
        let ratio = h.levels()[l].ratio_to_next().unwrap();
        let covered: u64 = h.levels()[l + 1]
            .patches()
            .iter()
            .map(|p| p.bx.coarsen(ratio).num_cells().unwrap())
            .sum();
        let eff = r.efficiency.unwrap();
        assert!((eff - r.flagged as f64 / covered as f64).abs() < 1e-12);
        // Buffer zones make clusters compact, so clustering does well above the 0.7
        // threshold on every level.
        assert!(eff > 0.7 && eff <= 1.0, "level {l}: {eff}");
    }
    let text = report.to_string();
    assert!(
        text.contains("efficiency") && text.contains("total"),
        "{text}"
    );
}

#[test]
fn same_seed_same_hierarchy_other_seed_another() {
    let opts = SynthOptions::default();
    let a = Preset::Data2.generate(&opts).unwrap();
    let b = Preset::Data2.generate(&opts).unwrap();
    assert_eq!(boxes(&a), boxes(&b));
    for (l, lev) in a.levels().iter().enumerate() {
        let p = lev.patches().len() / 2;
        for f in ["density", "temperature"] {
            let (va, vb) = (
                a.read_field(l, p, f).unwrap(),
                b.read_field(l, p, f).unwrap(),
            );
            assert!(va.iter().zip(&vb).all(|(x, y)| x.to_bits() == y.to_bits()));
        }
    }
    let other = SynthOptions {
        seed: opts.seed + 1,
        ..opts
    };
    let c = Preset::Data2.generate(&other).unwrap();
    assert_ne!(boxes(&a), boxes(&c));
    let (va, vc) = (
        a.read_field(0, 0, "density").unwrap(),
        c.read_field(0, 0, "density").unwrap(),
    );
    let differ = va.iter().zip(&vc).filter(|(x, y)| x != y).count();
    assert!(differ > va.len() * 9 / 10, "{differ} of {}", va.len());
}

#[test]
fn finer_levels_nest_with_a_margin_and_align_to_blocks() {
    let h = Preset::Data2.generate(&SynthOptions::default()).unwrap();
    let mut saw_ratio_4 = false;
    for l in 1..h.levels().len() {
        let coarse = &h.levels()[l - 1];
        let ratio = coarse.ratio_to_next().unwrap();
        saw_ratio_4 |= ratio[0] == 4;
        let parents: Vec<IBox> = coarse.patches().iter().map(|p| p.bx).collect();
        let index = BoxIndex::new(&parents);
        for p in h.levels()[l].patches() {
            // Whole blocks of two parent cells, refined: corners on multiples of 2r.
            assert!(
                p.bx.is_coarsenable(ratio.map(|r| 2 * r)),
                "level {l} {}",
                p.bx
            );
            // The parent cells under the patch and one cell around it (inside the
            // domain) are all covered by the parent level.
            let around = p.bx.coarsen(ratio).grow(1).intersect(&coarse.domain());
            let covered: u64 = index
                .candidates(&around)
                .into_iter()
                .map(|i| parents[i].intersect(&around).num_cells().unwrap())
                .sum();
            assert_eq!(covered, around.num_cells().unwrap(), "level {l} {}", p.bx);
        }
    }
    assert!(saw_ratio_4, "the presets mix refinement ratios");
}

#[test]
fn max_levels_truncates() {
    let opts = SynthOptions {
        max_levels: Some(2),
        ..SynthOptions::default()
    };
    let (h, report) = Preset::Data3.generate_with_report(&opts).unwrap();
    assert_eq!(h.levels().len(), 2);
    assert_eq!(report.levels[1].efficiency, None);
    let full = Preset::Data1.generate(&SynthOptions::default()).unwrap();
    let one = SynthOptions {
        max_levels: Some(1),
        ..SynthOptions::default()
    };
    let root = Preset::Data1.generate(&one).unwrap();
    assert_eq!(root.num_patches(), 1);
    assert_eq!(boxes(&root)[0], boxes(&full)[0]);
}

#[test]
fn presets_by_name() {
    for p in Preset::ALL {
        assert_eq!(Preset::from_name(p.name()).unwrap(), p);
    }
    match Preset::from_name("data9") {
        Err(Error::UnknownName { kind, choices, .. }) => {
            assert_eq!(kind, "preset");
            assert_eq!(choices, ["data1", "data2", "data3", "data4"]);
        }
        other => panic!("{other:?}"),
    }
    let h = Preset::Data1.generate(&SynthOptions::default()).unwrap();
    assert_eq!(h.origin(), "synth:data1");
    assert_eq!(h.geometry().prob_hi, [1.0; 3]);
    assert_eq!(h.levels()[0].domain(), IBox::new([0; 3], [32; 3]));
}
