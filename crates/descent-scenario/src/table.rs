//! Atmosphere tables as files: a CSV with a header naming `altitude_m`, `density_kg_m3`
//! and optionally `temperature_k`, `#` lines as comments, read into the engine's
//! [`AtmosphereTable`] (which checks the rows).

use descent_core::model::atmosphere::{AtmosphereTable, TableError, TableRow};

/// Reads a table; errors name the line.
pub fn read_table(text: &str) -> Result<AtmosphereTable, TableError> {
    let mut reader =
        csv::ReaderBuilder::new().comment(Some(b'#')).trim(csv::Trim::All).from_reader(text.as_bytes());
    let headers = reader.headers().map_err(|e| TableError::at(None, e.to_string()))?.clone();
    let column = |name: &str| headers.iter().position(|h| h == name);
    let altitude_col = column("altitude_m").ok_or_else(|| {
        TableError::at(
            None,
            format!("no `altitude_m` column (header is `{}`)", headers.iter().collect::<Vec<_>>().join(",")),
        )
    })?;
    let density_col =
        column("density_kg_m3").ok_or_else(|| TableError::at(None, "no `density_kg_m3` column"))?;
    let temperature_col = column("temperature_k");

    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| TableError::at(e.position().map(|p| p.line()), e.to_string()))?;
        let line = record.position().map(|p| p.line());
        let number = |col: usize, what: &str| -> Result<f64, TableError> {
            let field = record.get(col).unwrap_or("");
            field
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| TableError::at(line, format!("{what} `{field}` is not a finite number")))
        };
        rows.push(TableRow {
            line,
            altitude_m: number(altitude_col, "altitude")?,
            density_kg_m3: number(density_col, "density")?,
            temperature_k: temperature_col.map(|col| number(col, "temperature")).transpose()?,
        });
    }
    AtmosphereTable::from_rows(&rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GRAM: &str = include_str!("../../../scenarios/atmospheres/mars_gram_2010_nominal.csv");

    #[test]
    fn the_shipped_table_reads_as_the_engine_reference_has_it() {
        let table = read_table(GRAM).unwrap();
        assert_eq!(&table, &*descent_core::reference::mars_gram_table());
    }

    #[test]
    fn bad_tables_are_refused_with_their_line() {
        let unsorted = read_table("altitude_m,density_kg_m3\n0,1\n10,0.5\n5,0.6\n").unwrap_err();
        assert_eq!(unsorted.line, Some(4));
        assert!(unsorted.message.contains("increase"));
        let negative = read_table("altitude_m,density_kg_m3\n0,1\n10,-0.5\n").unwrap_err();
        assert!(negative.message.contains("must be > 0"));
        let missing = read_table("h,rho\n0,1\n").unwrap_err();
        assert!(missing.message.contains("altitude_m"));
        let text = read_table("altitude_m,density_kg_m3\n0,abc\n").unwrap_err();
        assert!(text.message.contains("abc"));
    }
}
