# World-side backend plugins.
