"""The run-file loader: the YAML schema, line-located errors, includes, load-time checks and run queries."""
