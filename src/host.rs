//! What the machine lets this process take: its memory (Linux's /proc and cgroup files). The
//! layers above check what they are about to allocate against it: a render's film and tables
//! (`render::host_memory`), an image's texels (`scene::gltf`).

/// The memory this process may still take, where the system says: the least of Linux's
/// MemAvailable, what a cgroup v2 memory limit leaves and what the address-space limit (`ulimit
/// -v`) leaves. None where none of them is known.
pub fn available() -> Option<u64> {
    let read = |path: &str| std::fs::read_to_string(path).ok();
    let number = |text: String| text.trim().parse::<u64>().ok();
    let mut known = Vec::new();
    known.extend(read("/proc/meminfo").and_then(|m| kib_field(&m, "MemAvailable:")));
    if let (Some(limit), Some(used)) = (read("/sys/fs/cgroup/memory.max").and_then(number), read("/sys/fs/cgroup/memory.current").and_then(number)) {
        known.push(limit.saturating_sub(used));
    }
    let address_space = read("/proc/self/limits").and_then(|l| l.lines().find_map(|l| l.strip_prefix("Max address space")?.split_whitespace().next()?.parse::<u64>().ok()));
    if let (Some(limit), Some(used)) = (address_space, read("/proc/self/status").and_then(|s| kib_field(&s, "VmSize:"))) {
        known.push(limit.saturating_sub(used));
    }
    known.into_iter().min()
}

/// The most resident memory this process has held (Linux's VmHWM), where the system says.
pub fn peak() -> Option<u64> {
    kib_field(&std::fs::read_to_string("/proc/self/status").ok()?, "VmHWM:")
}

/// A `KEY: N kB` line of a /proc file, in bytes.
fn kib_field(text: &str, key: &str) -> Option<u64> {
    Some(text.lines().find_map(|l| l.strip_prefix(key))?.trim().strip_suffix("kB")?.trim().parse::<u64>().ok()? * 1024)
}
