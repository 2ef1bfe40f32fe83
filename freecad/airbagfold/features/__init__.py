"""App-side FeaturePython proxies (never import FreeCADGui here).

Module and class names are stored in saved documents: never rename them.
"""
