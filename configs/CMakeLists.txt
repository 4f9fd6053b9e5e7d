# Protobuf schemas of every configuration file (models and scenarios are data): configs/schema.
add_subdirectory(schema)
