//! A UTC timestamp for default run-folder names.

/// `YYYYMMDD-HHMMSS` (UTC) of the current time.
pub fn utc_timestamp() -> String {
    chrono::Utc::now().format("%Y%m%d-%H%M%S").to_string()
}

#[cfg(test)]
mod tests {
    use chrono::NaiveDateTime;

    #[test]
    fn is_the_current_utc_time_in_folder_name_form() {
        let ts = super::utc_timestamp();
        assert_eq!(ts.len(), 15, "{ts}");
        let t = NaiveDateTime::parse_from_str(&ts, "%Y%m%d-%H%M%S")
            .unwrap_or_else(|e| panic!("{ts}: {e}"))
            .and_utc()
            .timestamp();
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs()) as i64;
        assert!((now - t).abs() <= 2, "{ts} is not now ({now})");
    }
}
