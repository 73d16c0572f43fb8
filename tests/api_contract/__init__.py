"""API contract tests: the committed OpenAPI document, schemathesis fuzzing, generated client."""
