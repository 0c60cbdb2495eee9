//! The README's images are what its commands draw: `scripts/docs-images.sh --out DIR` redraws
//! every `docs/*.png` the README shows, and each must equal the committed one (same size, at
//! most 0.1 % of pixels different: the colours of values that sit on an 8-bit step may differ
//! between CPUs' vector paths). A stale image fails here, so CI fails.

use std::path::Path;

#[test]
fn docs_images_are_what_the_readme_commands_draw() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = tempfile::tempdir().unwrap();
    let st = std::process::Command::new(root.join("scripts/docs-images.sh"))
        .arg("--out")
        .arg(out.path())
        .env("WSMAP_BIN", env!("CARGO_BIN_EXE_wsmap"))
        .status()
        .unwrap();
    assert!(st.success(), "scripts/docs-images.sh failed");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let mut compared = 0;
    for entry in std::fs::read_dir(out.path()).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        assert!(
            readme.contains(&format!("(docs/{name})")),
            "the README does not show {name}"
        );
        let fresh = image::open(out.path().join(&name)).unwrap().to_rgb8();
        let committed = image::open(root.join("docs").join(&name))
            .unwrap()
            .to_rgb8();
        assert_eq!(fresh.dimensions(), committed.dimensions(), "{name}");
        let differ = fresh
            .pixels()
            .zip(committed.pixels())
            .filter(|(a, b)| a != b)
            .count();
        let n = (fresh.width() * fresh.height()) as usize;
        assert!(
            differ * 1000 <= n,
            "docs/{name} is stale ({differ} of {n} pixels differ): run scripts/docs-images.sh and commit"
        );
        compared += 1;
    }
    assert_eq!(compared, 9, "every README image is redrawn");
}
