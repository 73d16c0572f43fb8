# openapi-python-client configuration for the tireopt API client (clients/python).
# Regenerate (after scripts/export_openapi.py), with the venv's ruff on PATH for the post hooks:
#   PATH=.venv/bin:$PATH .venv/bin/openapi-python-client generate --path openapi.json \
#     --config clients/openapi-client-config.yaml --output-path clients/python --overwrite
project_name_override: tireopt-client
package_name_override: tireopt_client
