//! The command's calls into the operating system and MPI, the only unsafe code of the binary:
//! the CPUs the process's parent may run on and the machine's online CPUs (`crate::cores`),
//! and the promise that the MPI world may move between threads (`crate::processes`).

/// The CPUs the process's parent may run on (its affinity), where the system tells.
pub fn parent_cores() -> Option<usize> {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: `set` is a plain bit set the call fills, of the size given; getppid and
        // CPU_COUNT read values only.
        let n = unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            let size = std::mem::size_of::<libc::cpu_set_t>();
            if libc::sched_getaffinity(libc::getppid(), size, &mut set) == 0 {
                libc::CPU_COUNT(&set) as usize
            } else {
                0
            }
        };
        if n > 0 {
            return Some(n);
        }
    }
    None
}

/// The machine's online CPUs, where the system tells.
pub fn online_cores() -> Option<usize> {
    #[cfg(unix)]
    {
        // SAFETY: sysconf reads a system value; it takes no pointer.
        let n = unsafe { libc::sysconf(libc::_SC_NPROCESSORS_ONLN) };
        if n > 0 {
            return Some(n as usize);
        }
    }
    None
}

/// The MPI world communicator's handle, which `processes::MpiRanks` keeps behind a mutex.
#[cfg(feature = "mpi")]
pub struct World(pub mpi::topology::SimpleCommunicator);

// SAFETY: MPI was initialized with the thread level Serialized (checked in
// `Processes::start`), under which any thread may call MPI as long as no two do at once; the
// handle is only reached through `MpiRanks::world`'s mutex, which makes the calls one at a
// time.
#[cfg(feature = "mpi")]
unsafe impl Send for World {}
