"""Operations: Docker/compose, configuration, PostgreSQL, workers, database copy, backup and restore."""
