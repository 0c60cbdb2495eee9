//! The names of staged files and folders: `.<target name>.wsmap-<host>-<pid>-<random>`,
//! beside their target, and the way back from such a name to the target's. A leaf (the
//! standard library and libc only): errors name paths through it ([`crate::error`]), and
//! [`super::staging`] stages and cleans up with it.

use std::ffi::OsStr;
use std::path::{Path, PathBuf};

/// This host's name, made safe for a file name.
pub(crate) fn host() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: gethostname writes at most buf.len() bytes into buf.
    let rc = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) };
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    let name = if rc == 0 {
        String::from_utf8_lossy(&buf[..end]).into_owned()
    } else {
        "host".into()
    };
    name.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

/// The longest file name most file systems take, bytes.
const NAME_MAX: usize = 255;
/// What a staging name adds after the prefix: tempfile's 6 random characters and the
/// `-dead`/`-old` suffixes of the signal handler and the mount-point swap.
const SUFFIX_ROOM: usize = 6 + 5;

/// The prefix of this process's staging names for `target_name`. The target name is cut
/// short (at a character boundary) where the whole staging name would pass NAME_MAX, so a
/// target named with 234–255 bytes still gets a staging name.
pub fn prefix(target_name: &OsStr) -> String {
    let tail = format!(".wsmap-{}-{}-", host(), std::process::id());
    let room = NAME_MAX.saturating_sub(1 + tail.len() + SUFFIX_ROOM);
    let name = target_name.to_string_lossy();
    let mut cut = name.len().min(room);
    while !name.is_char_boundary(cut) {
        cut -= 1;
    }
    format!(".{}{tail}", &name[..cut])
}

/// The target name a staging name (`.NAME.wsmap-HOST-PID-RANDOM`) stands for.
pub(crate) fn target_name(name: &OsStr) -> Option<&str> {
    let name = name.to_str()?.strip_prefix('.')?;
    let at = name.rfind(".wsmap-")?;
    let mut rest = name[at + ".wsmap-".len()..].rsplitn(3, '-');
    let (_random, pid) = (rest.next()?, rest.next()?);
    (rest.next().is_some() && pid.bytes().all(|b| b.is_ascii_digit()) && at > 0)
        .then(|| &name[..at])
}

/// `path` as the user asked for it: a staging folder's name in it replaced by its target's
/// (`out/.t_min.npy…` for an error inside `.out.wsmap-host-123-Xy/`, reads `out/t_min.npy`).
pub fn as_target(path: &Path) -> PathBuf {
    use std::path::Component;
    path.components()
        .filter(|c| !matches!(c, Component::CurDir))
        .map(|c| match c {
            Component::Normal(n) => target_name(n).map(OsStr::new).unwrap_or(n),
            other => other.as_os_str(),
        })
        .collect()
}
