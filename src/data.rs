//! Third-party data files, read where they are and never committed: a path the user gives,
//! else the folder in `QUAT_ANIM_DATA`, else `<workspace>/../shared/data`.
//!
//! Examples that miss a file print one line ([`MissingData`]) and exit with status 2; tests and
//! benchmarks print `skipped: <file> not found (<how to get it>)` and return
//! ([`DataFile::for_test`]), unless `QUAT_ANIM_REQUIRE_DATA` is set (CI sets it), where a missing
//! file fails the test instead of skipping it.

use bevy::app::AppExit;
use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The environment variable naming the folder that holds the data files (`models/`, `mocap/`).
pub const DATA_FOLDER_VAR: &str = "QUAT_ANIM_DATA";

/// The environment variable that turns a test's skip into a failure (CI sets it, so its tests
/// can never silently skip).
pub const REQUIRE_DATA_VAR: &str = "QUAT_ANIM_REQUIRE_DATA";

/// A third-party file the project reads: where it lies under the data folder, what it is, and
/// where a user can get it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DataFile {
    /// The path under the data folder, e.g. `models/Fox.glb`.
    pub path: &'static str,
    /// What the file is, in a few words.
    pub what: &'static str,
    /// Where a user can get it.
    pub source: &'static str,
}

/// The Khronos glTF sample Fox (the crowd, the `fox` example, the glTF import tests).
pub const FOX: DataFile = DataFile {
    path: "models/Fox.glb",
    what: "the Khronos glTF sample Fox, skinned, with Survey, Walk and Run",
    source: "Bevy's own repository ships it as assets/models/animated/Fox.glb",
};

/// The Khronos glTF sample CesiumMan, skinned, walking (the `fox` example's second
/// character).
pub const CESIUM_MAN: DataFile = DataFile {
    path: "models/CesiumMan.glb",
    what: "the Khronos glTF sample CesiumMan, skinned, walking",
    source: "it is in the Khronos glTF-Sample-Assets repository, Models/CesiumMan/glTF-Binary",
};

/// The Khronos InterpolationTest: STEP, LINEAR and CUBICSPLINE on translation, rotation
/// and scale, one animation each (the glTF import tests).
pub const INTERPOLATION_TEST: DataFile = DataFile {
    path: "models/InterpolationTest.glb",
    what: "the Khronos glTF sample InterpolationTest",
    source: "it is in the Khronos glTF-Sample-Assets repository, Models/InterpolationTest/glTF-Binary",
};

/// The Khronos AnimatedMorphCube: a cube with two morph targets and one LINEAR `weights`
/// animation (the morph-weights tests, the `fox` example).
pub const ANIMATED_MORPH_CUBE: DataFile = DataFile {
    path: "models/AnimatedMorphCube.glb",
    what: "the Khronos glTF sample AnimatedMorphCube",
    source: "it is in the Khronos glTF-Sample-Assets repository, Models/AnimatedMorphCube/glTF-Binary",
};

/// A Mixamo-skeleton BVH (the humanoid mapping tests).
pub const MIXAMO_BVH: DataFile = DataFile {
    path: "mocap/mixamo_freebvh.bvh",
    what: "a BVH on a Mixamo skeleton (mixamorig: joint names)",
    source: "it is in the bvh-python project's tests (tests/test_freebvh.bvh)",
};

/// The CMU walk (the `mocap` example, the BVH tests).
pub const CMU_WALK: DataFile = DataFile {
    path: "mocap/cmu_131_01.bvh",
    what: "the CMU walk, \"Start Walk Stop\"",
    source: "it is subject 131, take 01 of the CMU Motion Capture Database (mocap.cs.cmu.edu) in BVH form",
};

/// The folder the data files are looked up in: `QUAT_ANIM_DATA` when set, else
/// `<workspace>/../shared/data`.
#[must_use]
pub fn data_folder() -> PathBuf {
    match std::env::var_os(DATA_FOLDER_VAR) {
        Some(folder) if !folder.is_empty() => PathBuf::from(folder),
        _ => Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data"),
    }
}

/// A data file that is not where it was looked for. Its `Display` is the one line an example
/// prints: which file, what it is, where it was looked for and how to get it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MissingData {
    /// The file that is missing.
    pub file: DataFile,
    /// Where it was looked for.
    pub looked_at: PathBuf,
}

impl fmt::Display for MissingData {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "needs {} ({}), not found at {}: {}; put it there, pass its path, or set {} to the folder that holds {}",
            self.file.path,
            self.file.what,
            self.looked_at.display(),
            self.file.source,
            DATA_FOLDER_VAR,
            self.file.path,
        )
    }
}

impl std::error::Error for MissingData {}

impl MissingData {
    /// Prints the line to stderr and gives the exit an example's `main` returns: status 2.
    #[must_use]
    pub fn exit(&self) -> AppExit {
        eprintln!("{self}");
        AppExit::from_code(2)
    }
}

impl DataFile {
    /// Where the file is expected when no path is given: [`data_folder`] joined with
    /// [`DataFile::path`].
    #[must_use]
    pub fn default_path(&self) -> PathBuf {
        data_folder().join(self.path)
    }

    /// The file to read: `given` (a path from the command line) if there is one, else
    /// [`DataFile::default_path`].
    ///
    /// # Errors
    /// [`MissingData`] when that path is not a file.
    pub fn locate(&self, given: Option<&str>) -> Result<PathBuf, MissingData> {
        let path = given.map_or_else(|| self.default_path(), PathBuf::from);
        if path.is_file() {
            Ok(path)
        } else {
            Err(MissingData {
                file: *self,
                looked_at: path,
            })
        }
    }

    /// The file for a test or benchmark, or `None` after printing
    /// `skipped: <file> not found (<how to get it>)`, so a clone without the data still passes.
    ///
    /// # Panics
    /// When the file is missing and `QUAT_ANIM_REQUIRE_DATA` is set: CI must not skip.
    #[must_use]
    pub fn for_test(&self) -> Option<PathBuf> {
        match self.locate(None) {
            Ok(path) => Some(path),
            Err(missing) if std::env::var_os(REQUIRE_DATA_VAR).is_some() => {
                panic!("{REQUIRE_DATA_VAR} is set, and this {missing}")
            }
            Err(missing) => {
                // Straight to the stream, not through `eprintln!`, which the test harness
                // captures and shows only for failing tests: a skip must be seen.
                let _ = writeln!(
                    std::io::stderr(),
                    "skipped: {} not found ({})",
                    missing.looked_at.display(),
                    self.source
                );
                None
            }
        }
    }

    /// The file's bytes for a test or benchmark, or `None` where [`DataFile::for_test`] skips.
    ///
    /// # Panics
    /// When the file is there but cannot be read, or as [`DataFile::for_test`] does.
    #[must_use]
    pub fn read_for_test(&self) -> Option<Vec<u8>> {
        let path = self.for_test()?;
        Some(std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
    }

    /// The file's text for a test or benchmark, or `None` where [`DataFile::for_test`] skips.
    ///
    /// # Panics
    /// When the file is there but is not readable UTF-8, or as [`DataFile::for_test`] does.
    #[must_use]
    pub fn read_text_for_test(&self) -> Option<String> {
        let path = self.for_test()?;
        Some(std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_given_path_wins_and_a_missing_one_is_named_in_one_line() {
        let here = concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml");
        assert_eq!(FOX.locate(Some(here)), Ok(PathBuf::from(here)));
        let missing = FOX.locate(Some("/no/such/Fox.glb")).unwrap_err();
        assert_eq!(missing.looked_at, PathBuf::from("/no/such/Fox.glb"));
        let line = missing.to_string();
        assert!(!line.contains('\n'), "{line}");
        for part in [
            "models/Fox.glb",
            "/no/such/Fox.glb",
            "assets/models/animated/Fox.glb",
            DATA_FOLDER_VAR,
        ] {
            assert!(line.contains(part), "{line:?} lacks {part:?}");
        }
        // A folder is not the file.
        assert!(FOX.locate(Some(env!("CARGO_MANIFEST_DIR"))).is_err());
    }

    #[test]
    fn without_a_path_the_file_is_looked_for_under_the_data_folder() {
        assert_eq!(
            CMU_WALK.default_path(),
            data_folder().join("mocap/cmu_131_01.bvh")
        );
        match CMU_WALK.locate(None) {
            Ok(path) => assert_eq!(path, CMU_WALK.default_path()),
            Err(missing) => assert_eq!(missing.looked_at, CMU_WALK.default_path()),
        }
    }
}
