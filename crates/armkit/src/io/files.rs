//! Reading a URDF file from disk: a bounded read, and the ROS package folders its meshes name.

use std::io::Read;
use std::path::{Path, PathBuf};

use crate::io::urdf::MAX_URDF_BYTES;
use crate::{Error, Result};

/// Reads the URDF file at `path` as UTF-8, at most [`MAX_URDF_BYTES`]: the limit applies while reading (a
/// device such as `/dev/zero` or a growing file is refused after 16 MiB, not read to exhaustion).
///
/// Errors: the outer `io::Error` when the file cannot be opened or read (the caller words "not found"),
/// the inner [`Error::Urdf`] for an oversized or non-UTF-8 file.
pub fn read_urdf_file(path: &Path) -> std::io::Result<Result<String>> {
    let mut bytes = Vec::new();
    std::fs::File::open(path)?.take(MAX_URDF_BYTES as u64 + 1).read_to_end(&mut bytes)?;
    let urdf_err = |message: String| Error::Urdf { element: format!("file '{}'", path.display()), message };
    if bytes.len() > MAX_URDF_BYTES {
        return Ok(Err(urdf_err(format!("is more than armkit's limit of {} MiB", MAX_URDF_BYTES >> 20))));
    }
    Ok(String::from_utf8(bytes).map_err(|e| urdf_err(format!("is not UTF-8 text ({e})"))))
}

/// The folder of every ROS package named by a `package://PKG/...` mesh in `meshes`, as `(PKG, folder)`
/// sorted by name; a package that is not found is left out.
///
/// `PKG` is looked for, in order, as an ancestor of `urdf_dir` (itself included) called `PKG`, as a
/// folder `A/PKG` beside some ancestor `A`, and likewise under each entry of `search_path` (ROS's
/// `ROS_PACKAGE_PATH`): the rules of `catkin`'s package resolution without a package index.
pub fn package_roots<'a>(
    urdf_dir: &Path,
    meshes: impl Iterator<Item = &'a str>,
    search_path: &[PathBuf],
) -> Vec<(String, PathBuf)> {
    let mut names: Vec<&str> =
        meshes.filter_map(|m| m.strip_prefix("package://")).filter_map(|r| r.split('/').next()).collect();
    names.sort_unstable();
    names.dedup();
    let roots: Vec<&Path> = urdf_dir.ancestors().chain(search_path.iter().map(PathBuf::as_path)).collect();
    names
        .into_iter()
        .filter(|pkg| !pkg.is_empty())
        .filter_map(|pkg| {
            roots.iter().find_map(|root| {
                if root.file_name().is_some_and(|n| n == pkg) && root.is_dir() {
                    return Some((pkg.to_string(), root.to_path_buf()));
                }
                let inside = root.join(pkg);
                inside.is_dir().then(|| (pkg.to_string(), inside))
            })
        })
        .collect()
}
