"""File formats: waypoints (CSV, QGroundControl .plan), city footprints (GeoJSON)."""
from .geojson import city_from_geojson
from .waypoints import read_csv_waypoints, read_plan, read_waypoints, write_csv_waypoints, write_plan

__all__ = [
    "city_from_geojson",
    "read_csv_waypoints",
    "write_csv_waypoints",
    "read_plan",
    "write_plan",
    "read_waypoints",
]
