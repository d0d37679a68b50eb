//! ldem-report: figures and report.
