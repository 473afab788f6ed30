#!/bin/sh
# Rewrites docs/scenario.md, the key table generated from src/scenario/schema.rs, and checks it.
set -e
cd "$(dirname "$0")/.."
GELCRAWL_BLESS_SCENARIO=1 cargo test --release --test scenario_schema docs_scenario_md_is_generated_from_the_schema
