"""Planning: goal allocation, route construction, CP-SAT scheduling and plan export."""
